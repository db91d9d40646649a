//! A headless OpenGL context for MuJoCo's renderer: EGL without a display (Mesa's surfaceless
//! platform, or the default display where there is one), loaded at run time so that gaitforge
//! builds and trains on machines without any GL library (docs/video.md, "Requirements").

use khronos_egl as egl;

/// Debian's packages that give a headless EGL + OpenGL (Mesa's software renderer included).
pub const GL_PACKAGES: &str = "libegl1 libegl-mesa0 libgl1 libgl1-mesa-dri";

/// The EGL library's name, as the dynamic loader finds it.
pub const EGL_LIBRARY: &str = "libEGL.so.1";

/// `EGL_PLATFORM_SURFACELESS_MESA` (EGL_MESA_platform_surfaceless): a display that needs no
/// window system.
const PLATFORM_SURFACELESS_MESA: egl::Enum = 0x31DD;

/// Why no OpenGL context could be made.
#[derive(Debug, thiserror::Error)]
pub enum GlError {
    #[error(
        "no headless OpenGL: {why}. Rendering needs EGL and Mesa's OpenGL drivers; on Debian \
         or Ubuntu install them with `apt-get install {GL_PACKAGES}`"
    )]
    Unavailable { why: String },
}

fn unavailable(why: impl Into<String>) -> GlError {
    GlError::Unavailable { why: why.into() }
}

/// An OpenGL context, current on the thread that made it. MuJoCo draws into its own
/// off-screen framebuffer, so the context has no surface.
pub struct GlContext {
    egl: egl::DynamicInstance<egl::EGL1_5>,
    display: egl::Display,
    context: egl::Context,
    /// Current on one thread only: not Send.
    _thread_bound: std::marker::PhantomData<*const ()>,
}

impl std::fmt::Debug for GlContext {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GlContext").finish_non_exhaustive()
    }
}

impl GlContext {
    /// Makes a context and makes it current on this thread.
    pub fn new() -> Result<GlContext, GlError> {
        Self::with_library(EGL_LIBRARY)
    }

    /// As [`GlContext::new`], with EGL from `library` (a file name the dynamic loader finds,
    /// or a path).
    pub fn with_library(library: &str) -> Result<GlContext, GlError> {
        // SAFETY: the library is asked for as an EGL implementation; khronos-egl checks that
        // every EGL 1.5 entry point it binds is present before it hands out the instance.
        let egl =
            unsafe { egl::DynamicInstance::<egl::EGL1_5>::load_required_from_filename(library) }
                .map_err(|e| unavailable(format!("cannot load {library} ({e})")))?;
        let display = open_display(&egl)?;
        let attributes = [
            egl::RED_SIZE,
            8,
            egl::GREEN_SIZE,
            8,
            egl::BLUE_SIZE,
            8,
            egl::DEPTH_SIZE,
            24,
            egl::STENCIL_SIZE,
            8,
            egl::SURFACE_TYPE,
            egl::PBUFFER_BIT,
            egl::RENDERABLE_TYPE,
            egl::OPENGL_BIT,
            egl::NONE,
        ];
        let config = egl
            .choose_first_config(display, &attributes)
            .map_err(|e| unavailable(format!("eglChooseConfig failed ({e})")))?
            .ok_or_else(|| unavailable("EGL offers no 8-bit RGB OpenGL configuration"))?;
        egl.bind_api(egl::OPENGL_API)
            .map_err(|e| unavailable(format!("EGL has no desktop OpenGL ({e})")))?;
        let context = egl
            .create_context(display, config, None, &[egl::NONE])
            .map_err(|e| unavailable(format!("eglCreateContext failed ({e})")))?;
        egl.make_current(display, None, None, Some(context))
            .map_err(|e| unavailable(format!("eglMakeCurrent without a surface failed ({e})")))?;
        Ok(GlContext {
            egl,
            display,
            context,
            _thread_bound: std::marker::PhantomData,
        })
    }
}

impl GlContext {
    /// Makes this context current on the calling thread (several renderers may share one).
    pub fn make_current(&self) -> Result<(), GlError> {
        self.egl
            .make_current(self.display, None, None, Some(self.context))
            .map_err(|e| unavailable(format!("eglMakeCurrent failed ({e})")))
    }
}

/// The surfaceless display first (headless servers), the default display otherwise.
fn open_display(egl: &egl::DynamicInstance<egl::EGL1_5>) -> Result<egl::Display, GlError> {
    let client_extensions = egl
        .query_string(None, egl::EXTENSIONS)
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut tried = Vec::new();
    if client_extensions.contains("EGL_MESA_platform_surfaceless") {
        // SAFETY: the surfaceless platform takes no native display (EGL_DEFAULT_DISPLAY).
        match unsafe {
            egl.get_platform_display(
                PLATFORM_SURFACELESS_MESA,
                egl::DEFAULT_DISPLAY,
                &[egl::ATTRIB_NONE],
            )
        } {
            Ok(d) => match egl.initialize(d) {
                Ok(_) => return Ok(d),
                Err(e) => tried.push(format!("surfaceless display: {e}")),
            },
            Err(e) => tried.push(format!("surfaceless display: {e}")),
        }
    }
    // SAFETY: EGL_DEFAULT_DISPLAY asks for the platform's default display.
    match unsafe { egl.get_display(egl::DEFAULT_DISPLAY) } {
        Some(d) => match egl.initialize(d) {
            Ok(_) => return Ok(d),
            Err(e) => tried.push(format!("default display: {e}")),
        },
        None => tried.push("no default display".into()),
    }
    Err(unavailable(format!(
        "EGL found no usable display ({})",
        tried.join("; ")
    )))
}

impl Drop for GlContext {
    fn drop(&mut self) {
        let _ = self.egl.make_current(self.display, None, None, None);
        // The display is not terminated: EGL shares it between all contexts of the process,
        // and another renderer on another thread may still be drawing through it.
        let _ = self.egl.destroy_context(self.display, self.context);
    }
}
