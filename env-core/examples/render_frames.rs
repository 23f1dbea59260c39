//! Renders each task's start pose (or a later moment of the analytic gait) to
//! PNG files, one per task: `<folder>/<task>.png`.
//!
//! ```text
//! cargo run --release -p env-core --example render_frames -- /tmp/frames
//! cargo run --release -p env-core --example render_frames -- /tmp/frames --seconds 3 --task stairs
//! ```
//! Options: `--seconds S` walks the task's gait (zero actions) for S seconds
//! before the frame (default 0: the start pose); `--task NAME` renders one
//! task only; `--width W`, `--height H`, `--distance M`, `--azimuth RAD`,
//! `--elevation RAD` set the camera (defaults: [`CameraConfig::default`]).

use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use env_core::env::{Env, EnvConfig, StepRecord, ACTION_DIM};
use env_core::render::{CameraConfig, Frame, Renderer};
use env_core::task::TaskKind;

struct Args {
    folder: PathBuf,
    seconds: f64,
    tasks: Vec<TaskKind>,
    camera: CameraConfig,
}

fn parse_args() -> Result<Args, String> {
    let mut folder = None;
    let mut args = Args {
        folder: PathBuf::new(),
        seconds: 0.0,
        tasks: TaskKind::ALL.to_vec(),
        camera: CameraConfig::default(),
    };
    let mut it = std::env::args().skip(1);
    while let Some(arg) = it.next() {
        if !arg.starts_with("--") {
            if folder.replace(PathBuf::from(&arg)).is_some() {
                return Err(format!("one output folder only (got a second: {arg})"));
            }
            continue;
        }
        let value = it.next().ok_or(format!("{arg} needs a value"))?;
        let number = || {
            value
                .parse::<f64>()
                .map_err(|_| format!("{arg}: not a number: {value}"))
        };
        let pixels = || {
            value
                .parse::<usize>()
                .map_err(|_| format!("{arg}: not a pixel count: {value}"))
        };
        match arg.as_str() {
            "--seconds" => {
                args.seconds = number()?;
                if !(args.seconds.is_finite() && args.seconds >= 0.0) {
                    return Err(format!("--seconds: must be >= 0 (got {value})"));
                }
            }
            "--task" => args.tasks = vec![TaskKind::from_name(&value).map_err(|e| e.to_string())?],
            "--width" => args.camera.width_px = pixels()?,
            "--height" => args.camera.height_px = pixels()?,
            "--distance" => args.camera.distance_m = number()?,
            "--azimuth" => args.camera.azimuth_rad = number()?,
            "--elevation" => args.camera.elevation_rad = number()?,
            _ => return Err(format!("unknown option {arg}")),
        }
    }
    args.folder = folder.ok_or("usage: render_frames <folder> [options]")?;
    Ok(args)
}

/// Steps `env` with zero actions (the task's analytic gait) for `seconds`.
fn walk(env: &mut Env, seconds: f64) -> Result<(), String> {
    let steps = (seconds / env.config().control_dt_s()).round() as usize;
    let action = [0.0; ACTION_DIM];
    let mut step = StepRecord::new(env.obs_layout().dim());
    for _ in 0..steps {
        let outcome = env
            .step(&action, step.buffers())
            .map_err(|e| e.to_string())?;
        if outcome.terminated || outcome.truncated {
            break;
        }
    }
    Ok(())
}

fn write_png(path: &Path, frame: &Frame) -> Result<(), String> {
    let file = File::create(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut encoder = png::Encoder::new(
        BufWriter::new(file),
        frame.width_px as u32,
        frame.height_px as u32,
    );
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder
        .write_header()
        .map_err(|e| format!("{}: {e}", path.display()))?;
    writer
        .write_image_data(&frame.rgb)
        .map_err(|e| format!("{}: {e}", path.display()))
}

fn run(args: Args) -> Result<(), String> {
    std::fs::create_dir_all(&args.folder).map_err(|e| format!("{}: {e}", args.folder.display()))?;
    for task in args.tasks {
        let config = EnvConfig::builtin(task);
        let mut renderer =
            Renderer::new(args.camera.clone(), &config.robot).map_err(|e| e.to_string())?;
        let mut env = Env::new(config, 0).map_err(|e| e.to_string())?;
        walk(&mut env, args.seconds)?;
        let frame = renderer.render(env.hexapod(), env.terrain());
        let path = args.folder.join(format!("{}.png", task.name()));
        write_png(&path, &frame)?;
        println!("{}", path.display());
    }
    Ok(())
}

fn main() -> ExitCode {
    match parse_args().and_then(run) {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("render_frames: {message}");
            ExitCode::FAILURE
        }
    }
}
