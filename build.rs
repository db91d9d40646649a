//! Finds the pinned MuJoCo, links it with an rpath, and (feature `regen-bindings`) regenerates
//! `src/mj/sys.rs` with bindgen.
//!
//! Lookup order (first hit wins):
//! 1. `MUJOCO_DIR`: a folder holding `include/mujoco/mujoco.h` and `libmujoco.so.3.17.0`
//!    (directly, or under `lib/` or `lib64/`).
//! 2. A `mujoco==3.17.0` importable by `python3` (the wheel keeps both inside the package folder).
//! 3. `python3 -m pip download --no-deps mujoco==3.17.0` into `target/mujoco-3.17.0/`, unzipped.

use std::path::{Path, PathBuf};
use std::process::Command;

const MUJOCO_VERSION: &str = "3.17.0";
const MUJOCO_VERSION_NUMBER: u32 = 3017000;

fn main() {
    println!("cargo:rerun-if-env-changed=MUJOCO_DIR");
    println!("cargo:rerun-if-changed=build.rs");

    let dir = match find_mujoco() {
        Ok(dir) => dir,
        Err(why) => fail(&why),
    };
    let lib_dir = match library_dir(&dir) {
        Some(lib_dir) => lib_dir,
        None => fail(&format!("{} has no {}", dir.display(), library_file_name())),
    };
    if let Err(why) = check_header_version(&dir) {
        fail(&why);
    }

    // The C half of the fatal-error guard (src/mj/fatal_guard.c): a static library that must
    // come before libmujoco on the link line, since it calls into it.
    println!("cargo:rerun-if-changed=src/mj/fatal_guard.c");
    cc::Build::new()
        .file("src/mj/fatal_guard.c")
        .include(dir.join("include"))
        .std("c11")
        .warnings(true)
        .compile("gaitforge_fatal_guard");

    // The wheel ships only the versioned file name, so link it verbatim and find it at run time
    // through an rpath (no LD_LIBRARY_PATH needed).
    println!("cargo:rustc-link-search=native={}", lib_dir.display());
    println!(
        "cargo:rustc-link-lib=dylib:+verbatim={}",
        library_file_name()
    );
    println!("cargo:rustc-link-arg=-Wl,-rpath,{}", lib_dir.display());
    // rustc-link-arg reaches only this package's own binaries and tests. A crate that depends
    // on gaitforge reads this folder as DEP_MUJOCO_LIB_DIR (Cargo.toml's `links`) and adds
    // the same rpath in its own build script (docs/deploy.md, "Using gaitforge as a library").
    println!("cargo:lib_dir={}", lib_dir.display());
    println!("cargo:rustc-env=GAITFORGE_MUJOCO_DIR={}", dir.display());

    #[cfg(feature = "regen-bindings")]
    regenerate_bindings(&dir);
}

fn library_file_name() -> String {
    format!("libmujoco.so.{MUJOCO_VERSION}")
}

fn fail(why: &str) -> ! {
    eprintln!(
        "\n\ngaitforge: cannot find MuJoCo {MUJOCO_VERSION}.\n  {why}\n\n\
         Fix one of these:\n  \
         - set MUJOCO_DIR to a folder with include/mujoco/mujoco.h and {lib}\n  \
         - `python3 -m pip install mujoco=={MUJOCO_VERSION}`\n  \
         - make sure `python3 -m pip download --no-deps mujoco=={MUJOCO_VERSION}` works \
         (python3 with pip and access to PyPI)\n",
        lib = library_file_name()
    );
    std::process::exit(1);
}

fn find_mujoco() -> Result<PathBuf, String> {
    if let Some(dir) = std::env::var_os("MUJOCO_DIR") {
        let dir = PathBuf::from(dir);
        return if dir.join("include/mujoco/mujoco.h").is_file() {
            Ok(dir)
        } else {
            Err(format!(
                "MUJOCO_DIR={} has no include/mujoco/mujoco.h",
                dir.display()
            ))
        };
    }
    if let Some(dir) = python_mujoco() {
        return Ok(dir);
    }
    download_wheel()
}

/// The package folder of an importable `mujoco` whose version is the pinned one.
fn python_mujoco() -> Option<PathBuf> {
    let out = Command::new("python3")
        .args([
            "-c",
            "import mujoco, os; print(mujoco.__version__); print(os.path.dirname(mujoco.__file__))",
        ])
        .output()
        .ok()?;
    if !out.status.success() {
        return None;
    }
    let text = String::from_utf8(out.stdout).ok()?;
    let mut lines = text.lines();
    let version = lines.next()?.trim();
    let dir = PathBuf::from(lines.next()?.trim());
    if version != MUJOCO_VERSION {
        println!(
            "cargo:warning=python3 has mujoco {version}, not {MUJOCO_VERSION}; fetching the pinned wheel"
        );
        return None;
    }
    (dir.join("include/mujoco/mujoco.h").is_file() && library_dir(&dir).is_some()).then_some(dir)
}

/// The cache lives under the target folder so `cargo clean` removes it and builds share it.
fn cache_dir() -> PathBuf {
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    // OUT_DIR = <target>/[<triple>/]<profile>/build/<pkg>-<hash>/out
    let target = out
        .ancestors()
        .find(|p| p.file_name().is_some_and(|n| n == "build"))
        .and_then(|build| build.parent())
        .and_then(|profile| profile.parent())
        .map(Path::to_path_buf)
        .unwrap_or(out);
    target.join(format!("mujoco-{MUJOCO_VERSION}"))
}

fn download_wheel() -> Result<PathBuf, String> {
    let cache = cache_dir();
    let dir = cache.join("mujoco");
    if dir.join("include/mujoco/mujoco.h").is_file() && library_dir(&dir).is_some() {
        return Ok(dir);
    }
    let wheels = cache.join("wheel");
    std::fs::create_dir_all(&wheels)
        .map_err(|e| format!("cannot create {}: {e}", wheels.display()))?;
    let status = Command::new("python3")
        .args(["-m", "pip", "download", "--no-deps", "--quiet", "--dest"])
        .arg(&wheels)
        .arg(format!("mujoco=={MUJOCO_VERSION}"))
        .status()
        .map_err(|e| format!("cannot run python3 ({e}); is python3 on PATH?"))?;
    if !status.success() {
        return Err(format!(
            "`python3 -m pip download --no-deps mujoco=={MUJOCO_VERSION}` failed ({status})"
        ));
    }
    let wheel = std::fs::read_dir(&wheels)
        .map_err(|e| format!("cannot list {}: {e}", wheels.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .find(|p| {
            p.file_name().and_then(|n| n.to_str()).is_some_and(|n| {
                n.starts_with(&format!("mujoco-{MUJOCO_VERSION}-")) && n.ends_with(".whl")
            })
        })
        .ok_or_else(|| {
            format!(
                "pip left no mujoco-{MUJOCO_VERSION} wheel in {}",
                wheels.display()
            )
        })?;
    unpack(&wheel, &cache)?;
    Ok(dir)
}

/// Unpacks the library and headers only, into a temporary folder renamed into place, so an
/// interrupted build never leaves a half-unpacked cache.
fn unpack(wheel: &Path, cache: &Path) -> Result<(), String> {
    let file =
        std::fs::File::open(wheel).map_err(|e| format!("cannot open {}: {e}", wheel.display()))?;
    let mut archive = zip::ZipArchive::new(file)
        .map_err(|e| format!("{} is not a wheel: {e}", wheel.display()))?;
    let staging = cache.join("staging");
    let _ = std::fs::remove_dir_all(&staging);
    let wanted_lib = format!("mujoco/{}", library_file_name());
    for i in 0..archive.len() {
        let mut entry = archive
            .by_index(i)
            .map_err(|e| format!("{}: entry {i}: {e}", wheel.display()))?;
        let name = entry
            .name()
            .map_err(|e| format!("{}: entry {i}: {e}", wheel.display()))?
            .into_owned();
        let keep = name == wanted_lib || (name.starts_with("mujoco/include/") && !entry.is_dir());
        if !keep {
            continue;
        }
        let Some(relative) = entry.enclosed_name() else {
            return Err(format!("{}: unsafe path {name}", wheel.display()));
        };
        let path = staging.join(relative);
        std::fs::create_dir_all(path.parent().expect("entry has a parent"))
            .map_err(|e| format!("cannot create {}: {e}", path.display()))?;
        let mut out = std::fs::File::create(&path)
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        std::io::copy(&mut entry, &mut out).map_err(|e| format!("cannot unpack {name}: {e}"))?;
    }
    let dir = cache.join("mujoco");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::rename(staging.join("mujoco"), &dir)
        .map_err(|e| format!("cannot move the unpacked wheel into {}: {e}", dir.display()))?;
    let _ = std::fs::remove_dir_all(&staging);
    Ok(())
}

fn library_dir(dir: &Path) -> Option<PathBuf> {
    [dir.to_path_buf(), dir.join("lib"), dir.join("lib64")]
        .into_iter()
        .find(|d| d.join(library_file_name()).is_file())
}

fn check_header_version(dir: &Path) -> Result<(), String> {
    let header = dir.join("include/mujoco/mujoco.h");
    let text = std::fs::read_to_string(&header)
        .map_err(|e| format!("cannot read {}: {e}", header.display()))?;
    let found = text
        .lines()
        .find_map(|l| l.strip_prefix("#define mjVERSION_HEADER"))
        .and_then(|v| v.trim().parse::<u32>().ok())
        .ok_or_else(|| format!("{} defines no mjVERSION_HEADER", header.display()))?;
    if found != MUJOCO_VERSION_NUMBER {
        return Err(format!(
            "{} is version {found}, gaitforge pins {MUJOCO_VERSION_NUMBER}",
            header.display()
        ));
    }
    Ok(())
}

#[cfg(feature = "regen-bindings")]
fn regenerate_bindings(dir: &Path) {
    let include = dir.join("include");
    let bindings = bindgen::Builder::default()
        .header(include.join("mujoco/mujoco.h").display().to_string())
        .clang_arg(format!("-I{}", include.display()))
        // mjv_/mjr_: the scene and the OpenGL renderer behind `play --video`
        // (docs/video.md); the UI toolkit (mjui_) stays out.
        .allowlist_function("mj_.*|mju_.*|mjs_.*|mjv_.*|mjr_.*")
        .allowlist_type("mj.*")
        .allowlist_var("mj.*")
        .blocklist_function("mjui_.*")
        .default_enum_style(bindgen::EnumVariation::Consts)
        .derive_default(false)
        .layout_tests(false)
        .generate_comments(false)
        .generate()
        .unwrap_or_else(|e| fail(&format!("bindgen failed on the MuJoCo headers: {e}")));
    let header = format!(
        "// Generated by bindgen from the MuJoCo {MUJOCO_VERSION} headers; do not edit.\n\
         // Regenerate with `cargo build --features regen-bindings` (needs libclang).\n"
    );
    let path = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").expect("cargo sets it"))
        .join("src/mj/sys.rs");
    let tmp = path.with_extension("rs.tmp");
    std::fs::write(&tmp, header + &bindings.to_string())
        .and_then(|_| std::fs::rename(&tmp, &path))
        .unwrap_or_else(|e| fail(&format!("cannot write {}: {e}", path.display())));
}
