//! Dev tool: per output frame, the largest local-rotation difference (degrees, non-root joints)
//! between a result and the source frame its report says it shows.
//! Usage: fidelity SOURCE.bvh RESULT.bvh REPORT.json [from to]
use std::error::Error;

use mosum_bvh::{ReadOptions, parse};

fn load(path: &str) -> Result<mosum_motion::Motion, Box<dyn Error>> {
    let bytes = std::fs::read(path).map_err(|e| format!("{path}: {e}"))?;
    Ok(parse(&bytes, &ReadOptions::default())?.file.to_motion()?)
}

fn main() -> Result<(), Box<dyn Error>> {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 4 {
        return Err("usage: fidelity SOURCE.bvh RESULT.bvh REPORT.json [from to]".into());
    }
    let (source, result) = (load(&args[1])?, load(&args[2])?);
    let report: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&args[3])?)?;
    let times: Vec<f64> = report["runs"][0]["source_times"]
        .as_array()
        .ok_or("the report has no runs[0].source_times")?
        .iter()
        .filter_map(|t| t.as_f64())
        .collect();
    if times.len() != result.num_frames() || source.num_frames() == 0 {
        return Err("the report's source times do not match the result".into());
    }
    let from: usize = args.get(4).map_or(Ok(0), |s| s.parse())?;
    let to: usize = args.get(5).map_or(Ok(result.num_frames()), |s| s.parse())?;
    for j in (from..to.min(result.num_frames())).step_by(10) {
        let k = (times[j].round() as usize).min(source.num_frames() - 1);
        let (mut worst, mut joint) = (0.0f64, 0);
        for i in 1..source.num_joints() {
            let a = result.rotation(j, i).angle_between(source.rotation(k, i)).to_degrees();
            if a > worst {
                worst = a;
                joint = i;
            }
        }
        println!(
            "{j:6} src {:9.2} worst {worst:7.3} deg at {}",
            times[j],
            source.skeleton().joint(joint).name
        );
    }
    // The largest joint moves between consecutive result frames.
    let joints = result.num_joints();
    let world = mosum_motion::world_positions_all(&result);
    let mut jumps: Vec<(f64, usize, usize)> = (1..result.num_frames())
        .flat_map(|f| {
            let world = &world;
            (0..joints).map(move |j| {
                ((world[f * joints + j] - world[(f - 1) * joints + j]).length(), f, j)
            })
        })
        .collect();
    jumps.sort_by(|a, b| b.0.total_cmp(&a.0));
    for (d, f, j) in jumps.iter().take(5) {
        println!("jump {d:8.3} at frame {f} joint {}", result.skeleton().joint(*j).name);
    }
    Ok(())
}
