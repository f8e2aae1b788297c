//! The writer: a [`BvhFile`] as BVH text with tab indentation, LF line ends and shortest
//! round-trip numbers, so that reading the output gives bit-identical values back.

use std::fmt;
use std::io;

use glam::DVec3;

use crate::model::BvhFile;

/// The file as BVH text.
///
/// Numbers use Rust's `{}` formatting of f64: the shortest digits that read back to the same
/// bits, never an exponent, and `-0` for negative zero. The hierarchy (names, channel lists,
/// End Sites, joint order) and the frame time are written exactly as stored. Blocks are
/// indented with one tab per level, up to 64 levels.
pub fn write(file: &BvhFile) -> String {
    let mut out = String::with_capacity(file.values().len() * 10 + file.num_joints() * 96);
    match write_fmt(file, &mut out) {
        Ok(()) => out,
        Err(fmt::Error) => unreachable!("writing to a String cannot fail"),
    }
}

/// Writes the file as BVH text (see [`write`]) to `out`; wrap files in a `BufWriter`.
pub fn write_to<W: io::Write>(file: &BvhFile, out: W) -> io::Result<()> {
    let mut adapter = IoAdapter { inner: out, error: None };
    match write_fmt(file, &mut adapter) {
        Ok(()) => adapter.inner.flush(),
        Err(fmt::Error) => {
            Err(adapter.error.unwrap_or_else(|| io::Error::other("formatting the BVH text failed")))
        }
    }
}

/// Lets the `fmt::Write` writer feed an `io::Write`, keeping the first I/O error.
struct IoAdapter<W> {
    inner: W,
    error: Option<io::Error>,
}

impl<W: io::Write> fmt::Write for IoAdapter<W> {
    fn write_str(&mut self, text: &str) -> fmt::Result {
        self.inner.write_all(text.as_bytes()).map_err(|error| {
            self.error = Some(error);
            fmt::Error
        })
    }
}

fn write_fmt(file: &BvhFile, out: &mut impl fmt::Write) -> fmt::Result {
    out.write_str("HIERARCHY\n")?;
    write_hierarchy(file, out)?;
    writeln!(out, "MOTION\nFrames: {}\nFrame Time: {}", file.num_frames(), file.frame_time_secs())?;
    for frame in 0..file.num_frames() {
        let mut first = true;
        for value in file.frame(frame) {
            if !first {
                out.write_char(' ')?;
            }
            first = false;
            write!(out, "{value}")?;
        }
        out.write_char('\n')?;
    }
    Ok(())
}

/// The joints in file order with an explicit stack of open blocks (no recursion).
fn write_hierarchy(file: &BvhFile, out: &mut impl fmt::Write) -> fmt::Result {
    let joints = file.joints();
    let mut open: Vec<usize> = Vec::new();
    for (index, joint) in joints.iter().enumerate() {
        while let Some(&top) = open.last() {
            if Some(top) == joint.parent {
                break;
            }
            open.pop();
            close_joint(file, top, open.len(), out)?;
        }
        let depth = open.len();
        indent(out, depth)?;
        let keyword = if joint.parent.is_none() { "ROOT" } else { "JOINT" };
        writeln!(out, "{keyword} {}", joint.name)?;
        indent(out, depth)?;
        out.write_str("{\n")?;
        write_offset(out, depth + 1, joint.offset)?;
        indent(out, depth + 1)?;
        write!(out, "CHANNELS {}", joint.channels.len())?;
        for channel in &joint.channels {
            write!(out, " {}", channel.name())?;
        }
        out.write_char('\n')?;
        open.push(index);
    }
    while let Some(top) = open.pop() {
        close_joint(file, top, open.len(), out)?;
    }
    Ok(())
}

/// The End Site (if any) and closing brace of a joint at `depth`.
fn close_joint(
    file: &BvhFile,
    joint: usize,
    depth: usize,
    out: &mut impl fmt::Write,
) -> fmt::Result {
    if let Some(end_site) = file.joints()[joint].end_site {
        indent(out, depth + 1)?;
        out.write_str("End Site\n")?;
        indent(out, depth + 1)?;
        out.write_str("{\n")?;
        write_offset(out, depth + 2, end_site)?;
        indent(out, depth + 1)?;
        out.write_str("}\n")?;
    }
    indent(out, depth)?;
    out.write_str("}\n")
}

fn write_offset(out: &mut impl fmt::Write, depth: usize, offset: DVec3) -> fmt::Result {
    indent(out, depth)?;
    writeln!(out, "OFFSET {} {} {}", offset.x, offset.y, offset.z)
}

/// Indentation stops growing at this depth, so the output of a pathologically deep hierarchy
/// stays linear in its size (real skeletons are far shallower).
const MAX_INDENT: usize = 64;

fn indent(out: &mut impl fmt::Write, depth: usize) -> fmt::Result {
    for _ in 0..depth.min(MAX_INDENT) {
        out.write_char('\t')?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{BvhJoint, Channel};

    #[test]
    fn writes_tabs_lf_end_sites_and_negative_zero() {
        let joints = vec![
            BvhJoint {
                name: "Hips".into(),
                parent: None,
                offset: DVec3::new(0.0, -0.0, 1.5),
                channels: vec![Channel::Yposition, Channel::Zrotation],
                end_site: None,
            },
            BvhJoint {
                name: "mixamorig:Head #1".into(),
                parent: Some(0),
                offset: DVec3::new(0.0, 10.0, 0.0),
                channels: vec![],
                end_site: Some(DVec3::new(0.0, 1e-7, 0.0)),
            },
        ];
        let file = BvhFile::new(joints, 0.0417083750417, 1, vec![-0.0, 1e21]).unwrap();
        let expected = "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 -0 1.5\n\tCHANNELS 2 Yposition Zrotation\n\
            \tJOINT mixamorig:Head #1\n\t{\n\t\tOFFSET 0 10 0\n\t\tCHANNELS 0\n\t\tEnd Site\n\t\t{\n\
            \t\t\tOFFSET 0 0.0000001 0\n\t\t}\n\t}\n}\nMOTION\nFrames: 1\n\
            Frame Time: 0.0417083750417\n-0 1000000000000000000000\n";
        assert_eq!(write(&file), expected);
        let mut bytes = Vec::new();
        write_to(&file, &mut bytes).unwrap();
        assert_eq!(bytes, expected.as_bytes());
    }
}
