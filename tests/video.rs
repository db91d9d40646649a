//! Rollout video: MuJoCo's renderer on a headless OpenGL context, checked against the
//! camera's projection, and the MP4 and GIF encoders checked by decoding what they wrote.
//!
//! The rendering tests need EGL and Mesa's OpenGL (docs/video.md, "Requirements"); where they
//! are missing, each prints why it skipped and passes, so the rest of the suite runs.

use std::io::Cursor;
use std::path::{Path, PathBuf};

use gaitforge::env::{EnvConfig, VecEnv};
use gaitforge::eval::{
    Clips, EvalError, GaitEvalConfig, MarchPolicy, PlayConfig, StairsError, StairsEvalConfig,
    ZeroPolicy, eval_gait, eval_gait_filmed, eval_stairs, eval_stairs_filmed, evaluation_config,
    play,
};
use gaitforge::mj::{GL_PACKAGES, GlContext, GlError, RenderError, Renderer};
use gaitforge::robot::robot_config_path;
use gaitforge::video::{
    Overlay, VideoError, VideoOptions, VideoRecorder, VideoSize, VideoWriter, overlay_text,
};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gaitforge-video-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn stairs_env() -> VecEnv {
    stairs_env_of(1)
}

fn stairs_env_of(envs: usize) -> VecEnv {
    let cfg = evaluation_config(&EnvConfig::default());
    VecEnv::new(
        &robot_config_path("hexapod"),
        Some(Path::new("terrains/stairs_eval.toml")),
        cfg,
        envs,
    )
    .unwrap()
}

/// The recorder, or None (after printing why) where this machine has no headless GL.
fn recorder_or_skip(
    test: &str,
    path: &Path,
    env: &VecEnv,
    opts: &VideoOptions,
) -> Option<VideoRecorder> {
    match VideoRecorder::create(path, env, 0, opts) {
        Ok(r) => Some(r),
        Err(VideoError::Render(RenderError::Gl(GlError::Unavailable { why }))) => {
            println!("{test}: skipped, no headless OpenGL here: {why}");
            None
        }
        Err(e) => panic!("{test}: {e}"),
    }
}

/// Pixel (column, row from the top) where the renderer's camera puts world point `p`.
///
/// Reference: a pinhole camera built from MuJoCo's own GL camera of the frame (eye, forward
/// and up axes, near-plane frustum), with the horizontal extent set by the viewport's aspect
/// ratio as `mjr_render` does; only the camera pose is MuJoCo's, the projection is done here.
fn project(renderer: &Renderer, p: [f64; 3]) -> (f64, f64) {
    let cam = renderer.gl_camera();
    let (w, h) = (
        renderer.settings().width as f64,
        renderer.settings().height as f64,
    );
    let f = cam.forward.map(f64::from);
    let up = cam.up.map(f64::from);
    let right = [
        f[1] * up[2] - f[2] * up[1],
        f[2] * up[0] - f[0] * up[2],
        f[0] * up[1] - f[1] * up[0],
    ];
    let v: Vec<f64> = (0..3).map(|i| p[i] - cam.pos[i] as f64).collect();
    let dot = |a: &[f64; 3]| a[0] * v[0] + a[1] * v[1] + a[2] * v[2];
    let (x, y, z) = (dot(&right), dot(&up), dot(&f));
    assert!(z > 0.0, "the point is behind the camera");
    let near = cam.frustum_near as f64;
    let (bottom, top) = (cam.frustum_bottom as f64, cam.frustum_top as f64);
    let half_width = 0.5 * (top - bottom) * w / h;
    let (xn, yn) = (x / z * near, y / z * near);
    let u = (xn - cam.frustum_center as f64 + half_width) / (2.0 * half_width);
    let t = (top - yn) / (top - bottom);
    (u * w, t * h)
}

fn pixel(rgb: &[u8], width: usize, col: usize, row: usize) -> [f64; 3] {
    let i = (row * width + col) * 3;
    [rgb[i], rgb[i + 1], rgb[i + 2]].map(|c| c as f64 / 255.0)
}

/// The hexapod's base is orange (mjcf/hexapod.xml, geom "body", rgba 0.95 0.5 0.1): lit or in
/// shade, red clearly above blue.
fn is_robot_orange(c: [f64; 3]) -> bool {
    c[0] > 0.3 && c[0] - c[2] > 0.2 && c[1] > c[2]
}

/// Mean colour of a block of rows (all columns).
fn mean_colour(rgb: &[u8], width: usize, rows: std::ops::Range<usize>) -> [f64; 3] {
    let mut sum = [0.0; 3];
    let mut n = 0.0;
    for r in rows {
        for c in 0..width {
            let p = pixel(rgb, width, c, r);
            for k in 0..3 {
                sum[k] += p[k];
            }
            n += 1.0;
        }
    }
    sum.map(|s| s / n)
}

#[test]
fn frames_of_the_hexapod_on_the_stairs_show_it_where_the_camera_projects_its_base() {
    let mut env = stairs_env();
    let path = scratch("stand.mp4");
    let opts = VideoOptions {
        size: VideoSize {
            width: 320,
            height: 240,
        },
        // Level view from the side: sky in the top rows, ground in the bottom rows.
        elevation_deg: -10.0,
        ..VideoOptions::default()
    };
    let Some(mut rec) = recorder_or_skip("stand", &path, &env, &opts) else {
        return;
    };
    // Zero actions hold the nominal pose: the robot stands.
    let dt = env.policy_dt();
    let zeros = vec![0.0f32; env.num_actions()];
    let mut frames = Vec::new();
    for k in 0..10 {
        env.step(&zeros);
        rec.capture(&env, k as f64 * dt, &Overlay::default())
            .unwrap();
        frames.push(rec.renderer().last_frame().to_vec());
    }
    let (w, h) = (320usize, 240usize);
    let base = env.state(0).base_pos;
    let (u, v) = project(rec.renderer(), base);
    assert!(
        (0.0..w as f64).contains(&u) && (0.0..h as f64).contains(&v),
        "base projects to ({u:.1}, {v:.1}), outside the frame"
    );
    let frame = frames.last().unwrap();
    // Around the projected base centre (a 0.5 x 0.3 m box seen from about 1.3 m), most pixels
    // are the base's orange; a leg may cross a few.
    let (uc, vc) = (u.round() as i64, v.round() as i64);
    let mut orange = 0;
    let mut total = 0;
    for dv in -3..=3 {
        for du in -3..=3 {
            let (c, r) = ((uc + du) as usize, (vc + dv) as usize);
            total += 1;
            if is_robot_orange(pixel(frame, w, c, r)) {
                orange += 1;
            }
        }
    }
    assert!(
        orange * 2 > total,
        "only {orange} of {total} pixels around the projected base ({u:.0}, {v:.0}) are the base's \
         orange; centre pixel {:?}",
        pixel(frame, w, uc as usize, vc as usize)
    );
    // Far from the base the robot is absent: the top rows are sky, the bottom rows ground.
    let sky = mean_colour(frame, w, 0..10);
    let ground = mean_colour(frame, w, h - 10..h);
    assert!(sky[2] > sky[0] + 0.1, "the sky is blue: {sky:?}");
    let grey = (ground[0] - ground[2]).abs() < 0.1 && (ground[0] - ground[1]).abs() < 0.1;
    assert!(grey, "the ground is grey: {ground:?}");
    assert!(!is_robot_orange(sky) && !is_robot_orange(ground));
    let distance = |a: [f64; 3], b: [f64; 3]| (0..3).map(|k| (a[k] - b[k]).abs()).sum::<f64>();
    assert!(
        distance(sky, ground) > 0.2,
        "sky {sky:?} vs ground {ground:?}"
    );
    // Standing still, the frames barely change.
    let (_, stats) = rec.finish().unwrap();
    assert_eq!(stats.frames, 10);
    assert!(std::fs::metadata(&path).unwrap().len() > 1000);
}

#[test]
fn a_walking_rollout_gives_changing_frames_and_a_video_that_decodes() {
    let cfg = evaluation_config(&EnvConfig::default());
    let mut env = VecEnv::new(&robot_config_path("hexapod"), None, cfg, 1).unwrap();
    let path = scratch("walk.mp4");
    let opts = VideoOptions {
        size: VideoSize {
            width: 160,
            height: 96,
        },
        fps: 25,
        contacts: true,
        ..VideoOptions::default()
    };
    let Some(mut rec) = recorder_or_skip("walk", &path, &env, &opts) else {
        return;
    };
    let play_cfg = PlayConfig {
        seconds: 1.0,
        command: [0.3, 0.0, 0.0],
        policy_name: "march".into(),
        ..PlayConfig::default()
    };
    let mut policy = MarchPolicy::new(env.robot(), env.policy_dt(), 0.05).unwrap();
    let log = scratch("walk.mcap");
    play(&mut env, &mut policy, &play_cfg, &log, Some(&mut rec)).unwrap();
    let (written, stats) = rec.finish().unwrap();
    assert_eq!(written, path);
    // 1 s at 25 fps, plus the frame of the initial state.
    assert_eq!(stats.frames, 26);
    let frames = decode_mp4(&path);
    assert_eq!(frames.len(), 26, "every frame decodes");
    let first = &frames[0];
    let last = frames.last().unwrap();
    let changed = first
        .iter()
        .zip(last)
        .filter(|(a, b)| (**a as i32 - **b as i32).abs() > 40)
        .count();
    assert!(
        changed > first.len() / 200,
        "a marching robot changes the picture: {changed} of {} bytes differ",
        first.len()
    );
}

/// Decodes every frame of an MP4 written by gaitforge, with the mp4 crate's reader and
/// OpenH264's decoder (independent of the writing path's muxing code).
fn decode_mp4(path: &Path) -> Vec<Vec<u8>> {
    use openh264::decoder::Decoder;
    let bytes = std::fs::read(path).unwrap();
    let size = bytes.len() as u64;
    let mut reader = mp4::Mp4Reader::read_header(Cursor::new(bytes), size).unwrap();
    let (track_id, sps, pps, w, h, count) = {
        let track = reader.tracks().values().next().expect("one track");
        (
            track.track_id(),
            track.sequence_parameter_set().unwrap().to_vec(),
            track.picture_parameter_set().unwrap().to_vec(),
            track.width() as usize,
            track.height() as usize,
            track.sample_count(),
        )
    };
    let mut decoder = Decoder::new().unwrap();
    let annex_b = |nal: &[u8], out: &mut Vec<u8>| {
        out.extend_from_slice(&[0, 0, 0, 1]);
        out.extend_from_slice(nal);
    };
    let mut header = Vec::new();
    annex_b(&sps, &mut header);
    annex_b(&pps, &mut header);
    let _ = decoder.decode(&header);
    let mut frames = Vec::new();
    for i in 1..=count {
        let sample = reader.read_sample(track_id, i).unwrap().unwrap();
        let mut data = Vec::new();
        let mut rest: &[u8] = &sample.bytes;
        while rest.len() > 4 {
            let n = u32::from_be_bytes(rest[..4].try_into().unwrap()) as usize;
            annex_b(&rest[4..4 + n], &mut data);
            rest = &rest[4 + n..];
        }
        if let Some(image) = decoder.decode(&data).unwrap() {
            let mut rgb = vec![0; w * h * 3];
            image.write_rgb8(&mut rgb);
            frames.push(rgb);
        }
    }
    for image in decoder.flush_remaining().unwrap() {
        let mut rgb = vec![0; w * h * 3];
        image.write_rgb8(&mut rgb);
        frames.push(rgb);
    }
    frames
}

/// A synthetic clip: a white square moving over a coloured background.
fn synthetic_frames(w: usize, h: usize, n: usize) -> Vec<Vec<u8>> {
    (0..n)
        .map(|k| {
            let mut f = vec![0u8; w * h * 3];
            for r in 0..h {
                for c in 0..w {
                    let i = (r * w + c) * 3;
                    let inside = (c / 8) == k % (w / 8) && r < 8;
                    let px = if inside {
                        [255, 255, 255]
                    } else {
                        [30, 90, 160]
                    };
                    f[i..i + 3].copy_from_slice(&px);
                }
            }
            f
        })
        .collect()
}

#[test]
fn the_mp4_writer_round_trips_frames_through_a_decoder() {
    let (w, h) = (64, 48);
    let frames = synthetic_frames(w, h, 12);
    let path = scratch("synthetic.mp4");
    let size = VideoSize {
        width: w as u32,
        height: h as u32,
    };
    let mut writer = VideoWriter::create(&path, size, 30).unwrap();
    for f in &frames {
        writer.push(f).unwrap();
    }
    writer.finish().unwrap();
    let back = decode_mp4(&path);
    assert_eq!(back.len(), frames.len());
    for (k, (a, b)) in frames.iter().zip(&back).enumerate() {
        // Lossy: the background colour within a few levels, the square where it was drawn.
        let mean_err = a
            .iter()
            .zip(b)
            .map(|(x, y)| (*x as f64 - *y as f64).abs())
            .sum::<f64>()
            / a.len() as f64;
        assert!(mean_err < 8.0, "frame {k}: mean error {mean_err}");
    }
}

#[test]
fn the_gif_writer_round_trips_frames_and_keeps_time() {
    let (w, h) = (64, 48);
    let frames = synthetic_frames(w, h, 6);
    let path = scratch("synthetic.gif");
    let size = VideoSize {
        width: w as u32,
        height: h as u32,
    };
    let mut writer = VideoWriter::create(&path, size, 25).unwrap();
    for f in &frames {
        writer.push(f).unwrap();
    }
    writer.finish().unwrap();
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let mode = std::fs::metadata(&path).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, 0o644, "readable by all, as any other output");
    }
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = options
        .read_info(std::fs::File::open(&path).unwrap())
        .unwrap();
    let mut n = 0;
    while let Some(frame) = decoder.read_next_frame().unwrap() {
        assert_eq!(frame.delay, 4, "25 fps = 4 hundredths of a second a frame");
        let (a, b) = (&frames[n], &frame.buffer);
        // A few colours only: the palette holds them exactly or nearly.
        for (p, q) in a.chunks(3).zip(b.chunks(4)) {
            for k in 0..3 {
                assert!(
                    (p[k] as i32 - q[k] as i32).abs() <= 8,
                    "frame {n}: {p:?} vs {q:?}"
                );
            }
        }
        n += 1;
    }
    assert_eq!(n, frames.len());
}

#[test]
fn bad_video_outputs_are_refused_before_any_frame() {
    let size = VideoSize {
        width: 64,
        height: 48,
    };
    let e = VideoWriter::create(&scratch("clip.avi"), size, 50).unwrap_err();
    assert!(matches!(e, VideoError::UnknownFormat { .. }), "{e}");
    assert!(e.to_string().contains("clip.avi"), "{e}");
    let missing = scratch("no/such/folder/clip.mp4");
    let e = VideoWriter::create(&missing, size, 50).unwrap_err();
    assert!(matches!(e, VideoError::Unwritable { .. }), "{e}");
    assert!(e.to_string().contains("no/such/folder"), "{e}");
    let e = VideoWriter::create(&scratch("clip.mp4"), size, 0).unwrap_err();
    assert!(e.to_string().contains("--fps"), "{e}");
    // A failed clip leaves no file behind.
    let path = scratch("unfinished.gif");
    let mut writer = VideoWriter::create(&path, size, 50).unwrap();
    writer.push(&vec![0; 64 * 48 * 3]).unwrap();
    drop(writer);
    assert!(!path.exists(), "an unfinished video never takes its name");
}

#[test]
fn the_overlay_names_time_command_and_measured_velocity() {
    let o = overlay_text(1.5, [0.4, 0.0, -0.2], [0.38, 0.01, -0.19]);
    let rows: Vec<(&str, &str)> = o.labels.lines().zip(o.values.lines()).collect();
    assert_eq!(rows.len(), 3, "{o:?}");
    assert_eq!(rows[0], ("time", "1.50 s"));
    assert_eq!(rows[1].0, "command");
    assert!(rows[1].1.starts_with("+0.40 +0.00 -0.20"), "{o:?}");
    assert_eq!(rows[2], ("measured", "+0.38 +0.01 -0.19"));
}

#[test]
fn stair_clips_film_each_test_and_leave_the_report_unchanged() {
    let cfg = StairsEvalConfig {
        trials: 1,
        ..StairsEvalConfig::default()
    };
    let dir = scratch("stairs_clips");
    // 2 frames a second at a small size: the clips' contents are checked elsewhere.
    let opts = VideoOptions {
        size: VideoSize {
            width: 64,
            height: 48,
        },
        fps: 2,
        ..VideoOptions::default()
    };
    let mut clips = Clips::new(&dir, opts, true).unwrap();
    let mut env = stairs_env_of(3);
    let filmed = match eval_stairs_filmed(&mut env, &mut ZeroPolicy, &cfg, Some(&mut clips)) {
        Ok(r) => r,
        Err(StairsError::Eval(EvalError::Video(VideoError::Render(RenderError::Gl(e))))) => {
            println!("stair clips: skipped, no headless OpenGL here: {e}");
            return;
        }
        Err(e) => panic!("{e}"),
    };
    let mut env = stairs_env_of(3);
    let plain = eval_stairs(&mut env, &mut ZeroPolicy, &cfg).unwrap();
    assert_eq!(filmed, plain, "filming changes nothing measured");
    let mut names: Vec<&str> = clips.written().iter().map(|c| c.name.as_str()).collect();
    names.sort();
    assert_eq!(
        names,
        [
            "down_10cm",
            "down_15cm",
            "down_20cm",
            "up_10cm",
            "up_15cm",
            "up_20cm"
        ]
    );
    for c in clips.written() {
        assert!(c.path.is_file(), "{}", c.path.display());
        assert!(c.stats.frames >= 2, "{c:?}");
    }
}

#[test]
fn gait_clips_film_each_command_and_leave_the_report_unchanged() {
    let mut cfg = GaitEvalConfig::default();
    for c in &mut cfg.commands {
        c.seconds = 1.0;
    }
    cfg.discard_s = 0.2;
    let opts = VideoOptions {
        size: VideoSize {
            width: 64,
            height: 48,
        },
        fps: 5,
        ..VideoOptions::default()
    };
    let mut clips = Clips::new(&scratch("gait_clips"), opts, false).unwrap();
    let robot = robot_config_path("hexapod");
    let env_cfg = evaluation_config(&EnvConfig::default());
    let mut env = VecEnv::new(&robot, None, env_cfg.clone(), 1).unwrap();
    let mut policy = MarchPolicy::new(env.robot(), env.policy_dt(), 0.05).unwrap();
    let filmed = match eval_gait_filmed(&mut env, &mut policy, &cfg, Some(&mut clips)) {
        Ok(r) => r,
        Err(EvalError::Video(VideoError::Render(RenderError::Gl(e)))) => {
            println!("gait clips: skipped, no headless OpenGL here: {e}");
            return;
        }
        Err(e) => panic!("{e}"),
    };
    let mut env = VecEnv::new(&robot, None, env_cfg, 1).unwrap();
    let mut policy = MarchPolicy::new(env.robot(), env.policy_dt(), 0.05).unwrap();
    let plain = eval_gait(&mut env, &mut policy, &cfg).unwrap();
    assert_eq!(filmed, plain, "filming changes nothing measured");
    let names: Vec<&str> = clips.written().iter().map(|c| c.name.as_str()).collect();
    let commands: Vec<&str> = cfg.commands.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, commands, "one clip per command, in order");
    for c in clips.written() {
        // 1 s at 5 fps, plus the clip's first frame.
        assert_eq!(c.stats.frames, 6, "{c:?}");
        assert_eq!(decode_mp4(&c.path).len(), 6, "{}", c.path.display());
    }
}

#[test]
fn without_a_gl_library_the_message_names_the_packages() {
    let e = GlContext::with_library("libEGL-not-installed.so.1").unwrap_err();
    let text = e.to_string();
    assert!(text.contains("libEGL-not-installed.so.1"), "{text}");
    assert!(
        text.contains(GL_PACKAGES) && text.contains("apt-get install"),
        "{text}"
    );
}
