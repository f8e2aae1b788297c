//! Generated hostile and unusual inputs: each malformed case fails with the right line and kind,
//! nothing panics or allocates from a declared count, deep and wide hierarchies parse.

mod common;

use common::assert_bit_identical;
use mosum_bvh::{ErrorKind, ReadOptions, parse, write};

const LENIENT: ReadOptions = ReadOptions { strict: false };
const STRICT: ReadOptions = ReadOptions { strict: true };

/// A valid two-joint file; the comments give the 1-based line numbers the tests refer to.
const BASE: &[&str] = &[
    "HIERARCHY",                                                                // 1
    "ROOT Hips",                                                                // 2
    "{",                                                                        // 3
    "\tOFFSET 0 0 0",                                                           // 4
    "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation", // 5
    "\tJOINT Spine",                                                            // 6
    "\t{",                                                                      // 7
    "\t\tOFFSET 0 10 0",                                                        // 8
    "\t\tCHANNELS 3 Zrotation Xrotation Yrotation",                             // 9
    "\t\tEnd Site",                                                             // 10
    "\t\t{",                                                                    // 11
    "\t\t\tOFFSET 0 5 0",                                                       // 12
    "\t\t}",                                                                    // 13
    "\t}",                                                                      // 14
    "}",                                                                        // 15
    "MOTION",                                                                   // 16
    "Frames: 2",                                                                // 17
    "Frame Time: 0.04",                                                         // 18
    "1 2 3 4 5 6 7 8 9",                                                        // 19
    "9 8 7 6 5 4 3 2 1",                                                        // 20
];

fn base() -> Vec<String> {
    BASE.iter().map(|line| line.to_string()).collect()
}

/// BASE with 1-based line `number` replaced by `text` (which may hold several lines).
fn with_line(number: usize, text: &str) -> String {
    let mut lines = base();
    lines[number - 1] = text.to_string();
    lines.join("\n") + "\n"
}

/// The first `count` lines of BASE.
fn first_lines(count: usize) -> String {
    base()[..count].join("\n") + "\n"
}

/// Parses leniently and returns the error's (line, kind); panics if it parsed.
fn error(text: &str) -> (usize, ErrorKind) {
    error_bytes(text.as_bytes(), &LENIENT)
}

fn error_bytes(bytes: &[u8], options: &ReadOptions) -> (usize, ErrorKind) {
    match parse(bytes, options) {
        Ok(parsed) => panic!("parsed: {parsed:?}"),
        Err(error) => {
            assert_eq!(error.to_string(), format!("line {}: {}", error.line, error.kind));
            (error.line, error.kind)
        }
    }
}

#[test]
fn the_base_file_is_valid() {
    let parsed = parse(with_line(1, "HIERARCHY").as_bytes(), &STRICT).unwrap();
    assert_eq!(parsed.file.num_frames(), 2);
    assert_eq!(parsed.file.frame(1)[0], 9.0);
    assert_eq!(parsed.file.joints()[1].end_site, Some(glam::DVec3::new(0.0, 5.0, 0.0)));
}

#[test]
fn empty_and_binary_inputs_are_rejected() {
    assert_eq!(error_bytes(b"", &LENIENT), (1, ErrorKind::Empty));
    assert_eq!(error_bytes(b" \n\t\r\n", &LENIENT), (1, ErrorKind::Empty));
    assert_eq!(
        error_bytes(&[0x89, b'P', b'N', b'G', 0, 1, 2, 0xff], &LENIENT),
        (1, ErrorKind::NotUtf8)
    );
    let garbage: Vec<u8> = (0..4096u32).map(|i| (i.wrapping_mul(2654435761) >> 13) as u8).collect();
    assert!(parse(&garbage, &LENIENT).is_err());
    let (line, kind) = error("\0\0\0ELF\n");
    assert_eq!(line, 1);
    assert!(matches!(kind, ErrorKind::Unexpected { expected: "HIERARCHY", .. }));
}

#[test]
fn non_utf8_text_is_reported_with_its_line() {
    let mut bytes = with_line(6, "\tJOINT Sp\u{e9}ine").into_bytes();
    // Latin-1 e-acute instead of UTF-8.
    let at = bytes.windows(2).position(|w| w == [0xc3, 0xa9]).unwrap();
    bytes.splice(at..at + 2, [0xe9]);
    assert_eq!(error_bytes(&bytes, &LENIENT), (6, ErrorKind::NotUtf8));
}

#[test]
fn truncated_hierarchy_and_motion_sections_are_rejected() {
    let (line, kind) = error(&first_lines(9));
    assert_eq!(line, 9);
    assert!(kind.to_string().contains("close joint 'Spine' opened on line 6"), "{kind}");
    let (line, kind) = error(&first_lines(15));
    assert_eq!((line, kind.to_string()), (15, "unexpected end of file, expected MOTION".into()));
    let (line, kind) = error(&first_lines(17));
    assert_eq!(
        (line, kind.to_string()),
        (17, "unexpected end of file, expected Frame Time:".into())
    );
    let (line, kind) = error(&first_lines(18));
    assert_eq!((line, kind), (18, ErrorKind::NoFrameData { declared: 2, values: 9 }));
    assert_eq!(error(&first_lines(2)).0, 2);
}

#[test]
fn unbalanced_braces_are_rejected() {
    assert_eq!(error(&with_line(14, "\t}\n\t}")), (16, ErrorKind::UnmatchedClose));
    assert_eq!(error(&with_line(15, "}}")), (15, ErrorKind::UnmatchedClose));
    let (line, kind) = error(&with_line(15, ""));
    assert_eq!(line, 16);
    assert!(matches!(kind, ErrorKind::Unexpected { .. }), "{kind}");
    let (line, kind) = error(&with_line(7, ""));
    assert_eq!(line, 8);
    assert!(kind.to_string().contains("expected '{'"), "{kind}");
}

#[test]
fn nan_and_infinite_values_are_rejected_with_their_line() {
    for token in ["NaN", "nan", "inf", "-inf", "Infinity", "1e400"] {
        let (line, kind) = error(&with_line(20, &format!("9 8 7 6 {token} 4 3 2 1")));
        assert_eq!((line, kind), (20, ErrorKind::NonFinite(token.into())), "{token}");
        let (line, kind) = error(&with_line(8, &format!("\t\tOFFSET 0 {token} 0")));
        assert_eq!((line, kind), (8, ErrorKind::NonFinite(token.into())), "{token}");
    }
    assert_eq!(
        error(&with_line(19, "1 2 3 x 5 6 7 8 9")),
        (19, ErrorKind::InvalidNumber("x".into()))
    );
}

#[test]
fn bad_frame_times_are_rejected() {
    for time in ["0", "-0.04", "-0"] {
        assert_eq!(
            error(&with_line(18, &format!("Frame Time: {time}"))),
            (18, ErrorKind::BadFrameTime(time.into()))
        );
    }
    for time in ["nan", "inf"] {
        assert_eq!(
            error(&with_line(18, &format!("Frame Time: {time}"))),
            (18, ErrorKind::NonFinite(time.into()))
        );
    }
    assert_eq!(error(&with_line(17, "Frames: -2")).0, 17);
    assert_eq!(error(&with_line(17, "Frames: many")).0, 17);
}

#[test]
fn hierarchy_mistakes_name_their_line() {
    assert_eq!(
        error(&with_line(6, "\tJOINT Hips")),
        (6, ErrorKind::DuplicateName { name: "Hips".into(), first_line: 2 })
    );
    assert_eq!(
        error(&with_line(9, "\t\tCHANNELS 3 Zrotation Wrotation Yrotation")),
        (9, ErrorKind::UnknownChannel("Wrotation".into()))
    );
    assert_eq!(
        error(&with_line(9, "\t\tCHANNELS 4 Zrotation Xrotation Yrotation")),
        (9, ErrorKind::ChannelCount { declared: "4".into(), found: 3 })
    );
    assert_eq!(
        error(&with_line(9, "\t\tCHANNELS 1000000000000 Zrotation")),
        (9, ErrorKind::ChannelCount { declared: "1000000000000".into(), found: 1 })
    );
    assert_eq!(
        error(&with_line(16, "ROOT Other\nMOTION")),
        (16, ErrorKind::MultipleRoots("Other".into()))
    );
    assert_eq!(error(&with_line(6, "\tROOT Other")), (6, ErrorKind::MultipleRoots("Other".into())));
    assert_eq!(
        error(&with_line(8, "\t\tOFFSET 0 10")),
        (8, ErrorKind::ValueCount { expected: 3, found: 2 })
    );
    assert_eq!(error(&with_line(6, "\tJOINT")), (6, ErrorKind::MissingName("JOINT")));
    assert_eq!(error(&with_line(12, "\t\t\tCHANNELS 0")).0, 12);
    assert_eq!(error(&with_line(8, "")).0, 14);
}

#[test]
fn data_lines_with_wrong_value_counts() {
    let too_many = with_line(19, "1 2 3 4 5 6 7 8 9 10 11");
    assert_eq!(error(&too_many), (19, ErrorKind::ValueCount { expected: 9, found: 11 }));
    let short_middle = with_line(19, "1 2 3 4 5 6 7 8");
    assert_eq!(error(&short_middle), (19, ErrorKind::ValueCount { expected: 9, found: 8 }));
    // A truncated last line: dropped with a warning, or an error when strict.
    let short_last = with_line(20, "9 8 7 6 5");
    let parsed = parse(short_last.as_bytes(), &LENIENT).unwrap();
    assert_eq!(parsed.file.num_frames(), 1);
    assert_eq!(parsed.warnings.len(), 2, "{:?}", parsed.warnings);
    assert_eq!(parsed.warnings[0].line, 17);
    assert_eq!(parsed.warnings[1].line, 20);
    assert!(parsed.warnings[1].to_string().starts_with("line 20: dropped a truncated last frame"));
    let strict = error_bytes(short_last.as_bytes(), &STRICT);
    assert_eq!(strict, (20, ErrorKind::ValueCount { expected: 9, found: 5 }));
}

#[test]
fn a_huge_declared_frame_count_allocates_nothing_and_is_a_mismatch() {
    let text = with_line(17, "Frames: 1000000000000");
    let parsed = parse(text.as_bytes(), &LENIENT).unwrap();
    assert_eq!(parsed.file.num_frames(), 2);
    assert!(parsed.file.values().len() < 100);
    assert_eq!(parsed.warnings.len(), 1);
    assert_eq!(
        error_bytes(text.as_bytes(), &STRICT),
        (17, ErrorKind::FrameCount { declared: 1_000_000_000_000, found: 2 })
    );
    let more_than_u64 = with_line(17, "Frames: 100000000000000000000000");
    assert_eq!(error(&more_than_u64).0, 17);
}

#[test]
fn negative_zero_and_scientific_notation_survive_bit_for_bit() {
    let text =
        with_line(19, "-0 -0.0 1e-7 -1.5E+02 2.5e300 5e-324 0.1 -0.000000 123456789.123456789");
    let parsed = parse(text.as_bytes(), &STRICT).unwrap();
    let frame = parsed.file.frame(0);
    assert!(frame[0] == 0.0 && frame[0].is_sign_negative());
    assert!(frame[7].is_sign_negative());
    assert_eq!(frame[2], 1e-7);
    assert_eq!(frame[3], -150.0);
    assert_eq!(frame[5], 5e-324);
    let written = write(&parsed.file);
    assert!(written.contains("\n-0 -0 0.0000001 -150 "), "{written}");
    let data = written.lines().skip_while(|line| !line.starts_with("Frame Time")).skip(1);
    assert!(data.clone().all(|line| !line.contains(['e', 'E'])), "no exponents");
    assert!(data.clone().any(|line| line.len() > 300), "2.5e300 in full");
    let again = parse(written.as_bytes(), &STRICT).unwrap();
    assert_bit_identical(&parsed.file, &again.file, "negative zero");
}

#[test]
fn unusual_but_valid_layouts_are_accepted() {
    let text = "hierarchy\r\nroot My Hips #1 {\r\n  offset 1 2 3\r\n  channels 2 yrotation XPOSITION\r\
        joint mixamorig:Left Arm\n{\n offset 0 0 0\n CHANNELS 0\n End site {\n OFFSET 0 1 0\n }\n}\n\
        JOINT leaf\n{\nOFFSET 0 0 0\nCHANNELS 1 Zrotation\n}\n}\nmotion\nframes:3\nframe time:\t.5\n\
        \n1 2 3\n\n\n4 5 6\n7 8 9";
    let parsed = parse(text.as_bytes(), &STRICT).unwrap();
    let file = &parsed.file;
    let names: Vec<&str> = file.joints().iter().map(|j| j.name.as_str()).collect();
    assert_eq!(names, ["My Hips #1", "mixamorig:Left Arm", "leaf"]);
    assert_eq!(file.num_channels(), 3);
    assert_eq!(file.frame(2), &[7.0, 8.0, 9.0]);
    assert!(file.joints()[1].channels.is_empty());
    assert!(file.joints()[1].end_site.is_some());
    assert_eq!(file.frame_time_secs(), 0.5);
    let again = parse(write(file).as_bytes(), &STRICT).unwrap();
    assert_bit_identical(file, &again.file, "unusual layout");
}

#[test]
fn a_file_without_channels_keeps_its_frames() {
    let text =
        "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 0\n}\nMOTION\nFrames: 2\nFrame Time: 1\n\n\n";
    let file = parse(text.as_bytes(), &STRICT).unwrap().file;
    assert_eq!((file.num_frames(), file.num_channels()), (2, 0));
    let again = parse(write(&file).as_bytes(), &STRICT).unwrap().file;
    assert_eq!(again.num_frames(), 2);
    assert_eq!(file.to_motion().unwrap().num_frames(), 2);
}

/// A chain `depth` joints deep, each with 3 rotation channels, and one frame.
fn chain(depth: usize) -> String {
    let mut text = String::from("HIERARCHY\n");
    for level in 0..depth {
        let keyword = if level == 0 { "ROOT" } else { "JOINT" };
        text += &format!(
            "{keyword} j{level}\n{{\nOFFSET 0 1 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n"
        );
    }
    text += "End Site\n{\nOFFSET 0 1 0\n}\n";
    text += &"}\n".repeat(depth);
    text += &format!("MOTION\nFrames: 1\nFrame Time: 0.1\n{}\n", vec!["1.5"; depth * 3].join(" "));
    text
}

#[test]
fn nesting_a_thousand_levels_deep_parses_writes_and_converts() {
    let text = chain(1000);
    let file = parse(text.as_bytes(), &STRICT).unwrap().file;
    assert_eq!(file.num_joints(), 1000);
    assert_eq!(file.joints()[999].parent, Some(998));
    let again = parse(write(&file).as_bytes(), &STRICT).unwrap().file;
    assert_bit_identical(&file, &again, "deep");
    let motion = file.to_motion().unwrap();
    let (angle, _) = common::motion_difference(
        &motion,
        &file.with_motion(&motion).unwrap().to_motion().unwrap(),
    );
    assert!(angle < 1e-9);
}

#[test]
fn ten_thousand_joints_parse() {
    let mut text = String::from(
        "HIERARCHY\nROOT root\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\n",
    );
    for index in 0..10_000 {
        text += &format!(
            "JOINT limb {index}\n{{\nOFFSET 1 0 0\nCHANNELS 1 Yrotation\nEnd Site\n{{\nOFFSET 0 1 0\n}}\n}}\n"
        );
    }
    text += &format!(
        "}}\nMOTION\nFrames: 2\nFrame Time: 0.1\n{0}\n{0}\n",
        vec!["0.5"; 10_003].join(" ")
    );
    let file = parse(text.as_bytes(), &STRICT).unwrap().file;
    assert_eq!(file.num_joints(), 10_001);
    assert_eq!(file.num_channels(), 10_003);
    let again = parse(write(&file).as_bytes(), &STRICT).unwrap().file;
    assert_bit_identical(&file, &again, "wide");
    let deep = parse(chain(10_000).as_bytes(), &STRICT).unwrap().file;
    assert_eq!(deep.num_joints(), 10_000);
    // Indentation is capped, so writing a deep chain stays linear in size.
    let written = write(&deep);
    assert!(written.len() < 500 * 10_000, "{} bytes", written.len());
    assert_bit_identical(&deep, &parse(written.as_bytes(), &STRICT).unwrap().file, "deep chain");
}

#[test]
fn end_site_spellings_are_all_accepted() {
    for spelling in ["End Site", "End site", "END SITE", "EndSite", "end  site {"] {
        let text = with_line(10, &format!("\t\t{spelling}"));
        let text = if spelling.ends_with('{') {
            text.replacen("\t\t{\n\t\t\tOFFSET 0 5", "\t\t\tOFFSET 0 5", 1)
        } else {
            text
        };
        let file =
            parse(text.as_bytes(), &STRICT).unwrap_or_else(|e| panic!("{spelling}: {e}")).file;
        assert_eq!(file.joints()[1].end_site, Some(glam::DVec3::new(0.0, 5.0, 0.0)), "{spelling}");
    }
    assert_eq!(error(&with_line(10, "\t\tEnd Effector")).0, 10);
}

#[test]
fn a_joint_without_channels_line_is_a_warning_or_a_strict_error() {
    // Spine loses its CHANNELS line, so frames have the root's 6 values.
    let text = with_line(9, "").replace("1 2 3 4 5 6 7 8 9", "1 2 3 4 5 6");
    let text = text.replace("9 8 7 6 5 4 3 2 1", "1 2 3 4 5 6");
    let parsed = parse(text.as_bytes(), &LENIENT).unwrap();
    assert!(parsed.file.joints()[1].channels.is_empty());
    assert_eq!(parsed.warnings.len(), 1);
    assert_eq!(parsed.warnings[0].line, 14);
    let (line, kind) = error_bytes(text.as_bytes(), &STRICT);
    assert_eq!((line, kind), (14, ErrorKind::MissingChannels("Spine".into())));
}
