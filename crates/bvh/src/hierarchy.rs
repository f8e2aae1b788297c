//! The HIERARCHY section: an iterative (explicit stack) parser for ROOT, JOINT, End Site, OFFSET
//! and CHANNELS, so nesting depth is limited only by memory and time is linear in the file size.

use std::collections::HashMap;

use glam::DVec3;

use crate::error::{BvhError, ErrorKind, Warning, shorten};
use crate::lines::{Line, LineReader, is_blank, is_space, parse_number, tokens};
use crate::model::{BvhJoint, Channel};

/// A `{ ... }` block that is open (or declared and waiting for its `{`).
#[derive(Clone, Copy, Debug)]
enum Block {
    /// A ROOT or JOINT.
    Joint {
        /// Index in the joint list.
        index: usize,
        /// Line of its ROOT/JOINT keyword.
        line: usize,
        has_offset: bool,
        has_channels: bool,
        has_children: bool,
    },
    /// An End Site of joint `parent`.
    EndSite { parent: usize, line: usize, offset: Option<DVec3> },
}

impl Block {
    fn joint(index: usize, line: usize) -> Block {
        Block::Joint { index, line, has_offset: false, has_channels: false, has_children: false }
    }
}

/// The parser state between lines.
struct HierarchyParser<'s> {
    joints: Vec<BvhJoint>,
    /// Name -> line of its declaration, for duplicate detection.
    names: HashMap<String, usize>,
    /// Open blocks, innermost last.
    stack: Vec<Block>,
    /// A block whose keyword was read but not its `{`.
    pending: Option<Block>,
    strict: bool,
    warnings: &'s mut Vec<Warning>,
}

/// Reads `HIERARCHY` up to the `}` that closes the root; returns the joints in file order.
pub(crate) fn parse_hierarchy(
    reader: &mut LineReader<'_>,
    strict: bool,
    warnings: &mut Vec<Warning>,
) -> Result<Vec<BvhJoint>, BvhError> {
    let Some(first) = reader.next_nonblank() else {
        return Err(BvhError::new(1, ErrorKind::Empty));
    };
    let first = first?;
    match first.keyword() {
        Some((keyword, rest)) if keyword.eq_ignore_ascii_case("HIERARCHY") && is_blank(rest) => {}
        _ => return Err(first.unexpected("HIERARCHY")),
    }
    let root = reader.next_required("ROOT")?;
    let mut parser = HierarchyParser {
        joints: Vec::new(),
        names: HashMap::new(),
        stack: Vec::new(),
        pending: None,
        strict,
        warnings,
    };
    match root.keyword() {
        Some((keyword, rest)) if keyword.eq_ignore_ascii_case("ROOT") => {
            parser.declare_joint(&root, rest, None, "ROOT")?;
        }
        _ => return Err(root.unexpected("ROOT")),
    }
    loop {
        let Some(line) = reader.next_nonblank() else {
            return Err(parser.end_of_file(reader.last_number()));
        };
        if parser.line(&line?)? {
            return Ok(parser.joints);
        }
    }
}

/// Splits `rest` of a ROOT/JOINT/End Site line into its text and whether it ends with `{`.
fn split_open_brace(rest: &str) -> (&str, bool) {
    let text = rest.trim_matches(is_space);
    match text.strip_suffix('{') {
        Some(before) => (before.trim_end_matches(is_space), true),
        None => (text, false),
    }
}

impl HierarchyParser<'_> {
    /// Handles one non-blank line; returns true once the root's block has closed.
    fn line(&mut self, line: &Line<'_>) -> Result<bool, BvhError> {
        let Some((keyword, rest)) = line.keyword() else { return Ok(false) };
        if let Some(block) = self.pending.take() {
            if keyword == "{" && is_blank(rest) {
                self.stack.push(block);
                return Ok(false);
            }
            return Err(line.unexpected("'{'"));
        }
        if keyword.starts_with('}') {
            return self.close_braces(line);
        }
        let Some(top) = self.stack.last().copied() else {
            return Err(line.unexpected("'{'"));
        };
        match keyword.to_ascii_lowercase().as_str() {
            "offset" => self.offset(line, rest, top),
            "channels" => self.channels(line, rest, top),
            "joint" => match top {
                Block::Joint { index, .. } => {
                    if let Some(Block::Joint { has_children, .. }) = self.stack.last_mut() {
                        *has_children = true;
                    }
                    self.declare_joint(line, rest, Some(index), "JOINT")
                }
                Block::EndSite { .. } => {
                    Err(misplaced(line, "JOINT", "is not allowed in an End Site"))
                }
            },
            "end" => self.end_site(line, rest, top),
            "endsite" => self.end_site(line, &format!("Site {rest}"), top),
            "root" => {
                let (name, _) = split_open_brace(rest);
                Err(line.error(ErrorKind::MultipleRoots(shorten(name))))
            }
            _ => Err(line.unexpected("OFFSET, CHANNELS, JOINT, End Site or '}'")),
        }
        .map(|()| false)
    }

    /// A new ROOT or JOINT called by the rest of the line.
    fn declare_joint(
        &mut self,
        line: &Line<'_>,
        rest: &str,
        parent: Option<usize>,
        keyword: &'static str,
    ) -> Result<(), BvhError> {
        let (name, open) = split_open_brace(rest);
        if name.is_empty() {
            return Err(line.error(ErrorKind::MissingName(keyword)));
        }
        if name.ends_with('{') {
            return Err(line.error(ErrorKind::UnwritableName(shorten(name))));
        }
        if let Some(&first_line) = self.names.get(name) {
            return Err(line.error(ErrorKind::DuplicateName { name: shorten(name), first_line }));
        }
        self.names.insert(name.to_string(), line.number);
        let index = self.joints.len();
        self.joints.push(BvhJoint {
            name: name.to_string(),
            parent,
            offset: DVec3::ZERO,
            channels: Vec::new(),
            end_site: None,
        });
        self.open(Block::joint(index, line.number), open);
        Ok(())
    }

    fn open(&mut self, block: Block, brace_on_line: bool) {
        if brace_on_line {
            self.stack.push(block);
        } else {
            self.pending = Some(block);
        }
    }

    fn end_site(&mut self, line: &Line<'_>, rest: &str, top: Block) -> Result<(), BvhError> {
        let (site, open) = split_open_brace(rest);
        if !(site.is_empty() || site.eq_ignore_ascii_case("site")) {
            return Err(line.unexpected("End Site"));
        }
        let Block::Joint { index, .. } = top else {
            return Err(misplaced(line, "End Site", "is not allowed in an End Site"));
        };
        if self.joints[index].end_site.is_some() {
            return Err(misplaced(line, "End Site", "is repeated in this joint"));
        }
        self.open(Block::EndSite { parent: index, line: line.number, offset: None }, open);
        Ok(())
    }

    fn offset(&mut self, line: &Line<'_>, rest: &str, top: Block) -> Result<(), BvhError> {
        let offset = parse_offset(line, rest)?;
        let Some(block) = self.stack.last_mut() else { return Err(line.unexpected("'{'")) };
        match block {
            Block::Joint { has_children: true, .. } => {
                return Err(misplaced(line, "OFFSET", "comes after this joint's child joints"));
            }
            Block::Joint { has_offset: true, .. } | Block::EndSite { offset: Some(_), .. } => {
                return Err(misplaced(line, "OFFSET", "is repeated in this block"));
            }
            Block::Joint { has_offset, .. } => *has_offset = true,
            Block::EndSite { offset: slot, .. } => *slot = Some(offset),
        }
        if let Block::Joint { index, .. } = top {
            self.joints[index].offset = offset;
        }
        Ok(())
    }

    fn channels(&mut self, line: &Line<'_>, rest: &str, top: Block) -> Result<(), BvhError> {
        let Block::Joint { index, has_channels, has_children, .. } = top else {
            return Err(misplaced(line, "CHANNELS", "is not allowed in an End Site"));
        };
        if has_channels {
            return Err(misplaced(line, "CHANNELS", "is repeated in this joint"));
        }
        if has_children {
            return Err(misplaced(line, "CHANNELS", "comes after this joint's child joints"));
        }
        let mut parts = tokens(rest);
        let Some(count) = parts.next() else {
            return Err(line.unexpected("a channel count after CHANNELS"));
        };
        let names: Vec<&str> = parts.collect();
        if count.parse::<usize>().ok() != Some(names.len()) {
            let declared = shorten(count);
            return Err(line.error(ErrorKind::ChannelCount { declared, found: names.len() }));
        }
        let mut channels = Vec::with_capacity(names.len());
        for name in names {
            match Channel::from_name(name) {
                Some(channel) => channels.push(channel),
                None => return Err(line.error(ErrorKind::UnknownChannel(shorten(name)))),
            }
        }
        self.joints[index].channels = channels;
        if let Some(Block::Joint { has_channels, .. }) = self.stack.last_mut() {
            *has_channels = true;
        }
        Ok(())
    }

    /// A line of one or more `}`; returns true when the root closes.
    fn close_braces(&mut self, line: &Line<'_>) -> Result<bool, BvhError> {
        let text = line.text.trim_matches(is_space);
        if !text.chars().all(|c| c == '}' || is_space(c)) {
            return Err(line.unexpected("'}' alone on its line"));
        }
        for _ in text.chars().filter(|&c| c == '}') {
            if self.stack.is_empty() {
                return Err(line.error(ErrorKind::UnmatchedClose));
            }
            self.close_block(line)?;
        }
        Ok(self.stack.is_empty())
    }

    /// Pops the innermost block, checking it is complete.
    fn close_block(&mut self, line: &Line<'_>) -> Result<(), BvhError> {
        match self.stack.pop() {
            Some(Block::Joint { index, has_offset, has_channels, .. }) => {
                let name = &self.joints[index].name;
                if !has_offset {
                    let what = format!("joint '{}'", shorten(name));
                    return Err(line.error(ErrorKind::MissingOffset(what)));
                }
                if !has_channels {
                    if self.strict {
                        return Err(line.error(ErrorKind::MissingChannels(shorten(name))));
                    }
                    self.warnings.push(Warning {
                        line: line.number,
                        message: format!(
                            "joint '{}' has no CHANNELS line; read as CHANNELS 0",
                            shorten(name)
                        ),
                    });
                }
            }
            Some(Block::EndSite { parent, offset, .. }) => {
                let Some(offset) = offset else {
                    let what = format!("the End Site of '{}'", shorten(&self.joints[parent].name));
                    return Err(line.error(ErrorKind::MissingOffset(what)));
                };
                self.joints[parent].end_site = Some(offset);
            }
            None => return Err(line.error(ErrorKind::UnmatchedClose)),
        }
        Ok(())
    }

    /// The error for a file that ends inside the hierarchy.
    fn end_of_file(&self, last_line: usize) -> BvhError {
        let block = self.pending.or(self.stack.last().copied());
        let expected = match block {
            Some(Block::Joint { index, line, .. }) => format!(
                "'}}' to close joint '{}' opened on line {line}",
                shorten(&self.joints[index].name)
            ),
            Some(Block::EndSite { line, .. }) => {
                format!("'}}' to close the End Site opened on line {line}")
            }
            None => "the rest of the HIERARCHY".to_string(),
        };
        BvhError::new(last_line, ErrorKind::UnexpectedEnd { expected })
    }
}

fn misplaced(line: &Line<'_>, what: &'static str, problem: &'static str) -> BvhError {
    line.error(ErrorKind::Misplaced { what, problem })
}

/// Three numbers after OFFSET.
fn parse_offset(line: &Line<'_>, rest: &str) -> Result<DVec3, BvhError> {
    let mut values = [0.0; 3];
    let mut found = 0;
    for token in tokens(rest) {
        if found < 3 {
            values[found] = parse_number(token).map_err(|kind| line.error(kind))?;
        }
        found += 1;
    }
    if found != 3 {
        return Err(line.error(ErrorKind::ValueCount { expected: 3, found }));
    }
    Ok(DVec3::from_array(values))
}
