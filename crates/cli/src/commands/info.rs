//! `mosum info`: what a clip is made of: skeleton, frames, frame rate, channels, up axis, body
//! height, foot joints and how often each touches the floor.

use std::collections::BTreeMap;

use anyhow::{Context, Result};
use mosum_bvh::BvhFile;
use mosum_features::{BodyConfig, BodyFrame, ContactConfig, Contacts, FootJoints, FootSelection};
use serde_json::json;

use crate::args::InfoArgs;
use crate::commands::Ui;
use crate::input::load;

/// Rotation orders in use, as `"ZXY" -> number of joints`.
fn rotation_orders(file: &BvhFile) -> BTreeMap<String, usize> {
    let mut orders = BTreeMap::new();
    for joint in file.joints() {
        let axes: String = joint
            .channels
            .iter()
            .filter(|c| c.is_rotation())
            .map(|c| c.name().chars().next().unwrap_or('?'))
            .collect();
        let key = if axes.is_empty() { "none".to_string() } else { axes };
        *orders.entry(key).or_insert(0) += 1;
    }
    orders
}

pub(crate) fn run(args: &InfoArgs, ui: &Ui) -> Result<()> {
    let loaded = load(&args.input, &args.read, ui)?;
    let motion = &loaded.motion;
    let file = &loaded.file;
    let skeleton = motion.skeleton();
    let body = BodyFrame::detect(motion, &BodyConfig::default())
        .with_context(|| format!("{}: cannot find the body's up axis", loaded.name))?;
    let feet = FootJoints::detect(motion, &FootSelection::Auto)
        .with_context(|| format!("{}: cannot look for feet", loaded.name))?;
    let contacts = Contacts::compute(motion, &body, &feet, &ContactConfig::default())
        .with_context(|| format!("{}: cannot label contacts", loaded.name))?;
    let frames = motion.num_frames();
    let contact_share: Vec<(String, f64)> = feet
        .joints
        .iter()
        .enumerate()
        .map(|(foot, joint)| {
            let touching = (0..frames).filter(|&f| contacts.get(f, foot)).count();
            let share = if frames == 0 { 0.0 } else { touching as f64 / frames as f64 };
            (skeleton.joint(joint.joint).name.clone(), share)
        })
        .collect();
    let max_depth = (0..skeleton.num_joints()).map(|j| skeleton.depth(j)).max().unwrap_or(0);
    let end_sites = skeleton.joints().iter().filter(|j| j.end_site.is_some()).count();
    let root = &file.joints()[0];
    let root_channels: Vec<&str> = root.channels.iter().map(|c| c.name()).collect();
    let up = format!("{}{:?}", if body.up.negative { "-" } else { "+" }, body.up.axis);
    let orders = rotation_orders(file);
    let method = format!("{:?}", feet.method).to_lowercase();

    if args.json {
        let value = json!({
            "file": loaded.name,
            "root": root.name,
            "joints": skeleton.num_joints(),
            "end_sites": end_sites,
            "max_depth": max_depth,
            "channels": file.num_channels(),
            "root_channels": root_channels,
            "rotation_orders": orders,
            "frames": frames,
            "frame_time_secs": motion.frame_time_secs(),
            "fps": motion.fps(),
            "duration_secs": motion.duration_secs(),
            "up_axis": up,
            "body_height": body.body_height,
            "feet_found_by": method,
            "contact_share": contact_share.iter().map(|(n, s)| json!({"joint": n, "share": s})).collect::<Vec<_>>(),
        });
        println!("{}", serde_json::to_string_pretty(&value)?);
        return Ok(());
    }
    let orders_text: Vec<String> = orders.iter().map(|(o, n)| format!("{o} x{n}")).collect();
    println!("file          {}", loaded.name);
    println!(
        "skeleton      root '{}', {} joints, {} End Sites, depth {}",
        root.name,
        skeleton.num_joints(),
        end_sites,
        max_depth
    );
    println!("channels      {} (root: {})", file.num_channels(), root_channels.join(" "));
    println!("rotations     {}", orders_text.join(", "));
    println!("frames        {frames}");
    println!("frame time    {} s ({:.3} fps)", motion.frame_time_secs(), motion.fps());
    println!("duration      {:.3} s", motion.duration_secs());
    println!("up axis       {up}");
    println!("body height   {:.3} (file units)", body.body_height);
    if contact_share.is_empty() {
        println!("feet          none found");
    } else {
        let text: Vec<String> = contact_share
            .iter()
            .map(|(name, share)| format!("{name} {:.0}%", share * 100.0))
            .collect();
        println!("feet          {} (found by {method})", contact_share.len());
        println!("contacts      {}", text.join(", "));
    }
    Ok(())
}
