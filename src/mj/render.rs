//! MuJoCo's own renderer (`mjv_*` scene, `mjr_*` OpenGL) drawing one model into an off-screen
//! framebuffer on a headless context, read back as RGB pixels (docs/video.md).

use std::ffi::{CString, c_int};
use std::mem::MaybeUninit;

use super::gl_context::{GlContext, GlError};
use super::{Data, Model, fatal_guard, sys};

/// Geoms the scene can hold: a robot, its contacts and force arrows, with room to spare.
const MAX_GEOMS: c_int = 4000;

/// A camera that follows one body (MuJoCo's tracking camera: it looks at the body's subtree
/// centre of mass from a fixed distance, azimuth and elevation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackingCamera {
    /// Body id to follow (the base).
    pub body: usize,
    /// Distance from the look-at point, m.
    pub distance: f64,
    /// Azimuth, degrees: 90 looks along +y (the robot's left side when it walks along +x).
    pub azimuth_deg: f64,
    /// Elevation, degrees; negative looks down.
    pub elevation_deg: f64,
}

/// What to draw.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RenderSettings {
    pub width: u32,
    pub height: u32,
    pub camera: TrackingCamera,
    /// Draw contact points and contact force arrows.
    pub contacts: bool,
    /// Multisampling samples per pixel of the off-screen buffer (0: none).
    pub samples: u32,
}

/// Why a frame could not be rendered.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error(transparent)]
    Gl(#[from] GlError),
    #[error("MuJoCo's renderer could not start on this OpenGL context: {0}")]
    Context(String),
    #[error("the frame size {width}x{height} is not supported: {why}")]
    Size {
        width: u32,
        height: u32,
        why: String,
    },
    #[error("body {body} does not exist (the model has {nbody} bodies)")]
    Body { body: usize, nbody: usize },
    #[error("the overlay text contains a NUL byte")]
    Overlay,
}

/// One model's renderer. Not `Send`: its OpenGL context is current on the thread that made it.
pub struct Renderer {
    // Field order is drop order after `Drop::drop`: the GL context goes last.
    scene: Box<sys::mjvScene>,
    context: Box<sys::mjrContext>,
    camera: sys::mjvCamera,
    option: sys::mjvOption,
    perturb: sys::mjvPerturb,
    data: Data,
    model: Model,
    settings: RenderSettings,
    rgb: Vec<u8>,
    gl: GlContext,
}

impl std::fmt::Debug for Renderer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Renderer")
            .field("settings", &self.settings)
            .finish_non_exhaustive()
    }
}

impl Renderer {
    /// A renderer for `model` (copied, so that its off-screen buffer can be sized to the frame).
    pub fn new(model: &Model, settings: RenderSettings) -> Result<Renderer, RenderError> {
        let (w, h) = (settings.width, settings.height);
        if w < 16 || h < 16 || w > 8192 || h > 8192 || w % 2 != 0 || h % 2 != 0 {
            return Err(RenderError::Size {
                width: w,
                height: h,
                why: "width and height must be even and between 16 and 8192".into(),
            });
        }
        if settings.camera.body >= model.nbody() {
            return Err(RenderError::Body {
                body: settings.camera.body,
                nbody: model.nbody(),
            });
        }
        let gl = GlContext::new()?;
        let mut model = model.clone();
        {
            let global = &mut model.raw_mut().vis.global;
            global.offwidth = global.offwidth.max(w as c_int);
            global.offheight = global.offheight.max(h as c_int);
            model.raw_mut().vis.quality.offsamples = settings.samples.min(16) as c_int;
        }
        let data = Data::new(&model);

        let mut scene = Box::<sys::mjvScene>::new_uninit();
        // SAFETY: mjv_defaultScene initializes every field of the scene it is given (null
        // buffers, zero counts); mjv_makeScene then allocates its geom buffers for `model`.
        let scene = unsafe {
            sys::mjv_defaultScene(scene.as_mut_ptr());
            sys::mjv_makeScene(model.as_ptr(), scene.as_mut_ptr(), MAX_GEOMS);
            scene.assume_init()
        };
        let mut context = Box::<sys::mjrContext>::new_uninit();
        // SAFETY: mjr_defaultContext initializes every field; the guarded mjr_makeContext
        // needs an OpenGL context current on this thread, which `gl` is.
        let made = unsafe {
            sys::mjr_defaultContext(context.as_mut_ptr());
            fatal_guard::make_render_context(
                model.as_ptr(),
                context.as_mut_ptr(),
                font_scale(w) as c_int,
            )
        };
        // SAFETY: initialized by mjr_defaultContext, whatever mjr_makeContext did after.
        let context = unsafe { context.assume_init() };
        let mut renderer = Renderer {
            scene,
            context,
            // SAFETY: plain C structs, filled in just below by MuJoCo's default functions.
            camera: unsafe { MaybeUninit::zeroed().assume_init() },
            option: unsafe { MaybeUninit::zeroed().assume_init() },
            perturb: unsafe { MaybeUninit::zeroed().assume_init() },
            data,
            model,
            settings,
            rgb: vec![0; w as usize * h as usize * 3],
            gl,
        };
        made.map_err(RenderError::Context)?;
        // SAFETY: the context was made on the current GL context; setting the off-screen
        // buffer only binds MuJoCo's own framebuffer object.
        unsafe {
            sys::mjr_setBuffer(
                sys::mjtFramebuffer__mjFB_OFFSCREEN as c_int,
                &mut *renderer.context,
            )
        };
        let con = &renderer.context;
        if con.currentBuffer != sys::mjtFramebuffer__mjFB_OFFSCREEN as c_int
            || con.offWidth < w as c_int
            || con.offHeight < h as c_int
        {
            return Err(RenderError::Size {
                width: w,
                height: h,
                why: format!(
                    "the OpenGL driver gave an off-screen buffer of {}x{}",
                    con.offWidth, con.offHeight
                ),
            });
        }
        // SAFETY: each default function fills the whole struct it is given.
        unsafe {
            sys::mjv_defaultCamera(&mut renderer.camera);
            sys::mjv_defaultOption(&mut renderer.option);
            sys::mjv_defaultPerturb(&mut renderer.perturb);
        }
        let cam = settings.camera;
        renderer.camera.type_ = sys::mjtCamera__mjCAMERA_TRACKING as c_int;
        renderer.camera.trackbodyid = cam.body as c_int;
        renderer.camera.distance = cam.distance;
        renderer.camera.azimuth = cam.azimuth_deg;
        renderer.camera.elevation = cam.elevation_deg;
        let on = u8::from(settings.contacts);
        renderer.option.flags[sys::mjtVisFlag__mjVIS_CONTACTPOINT as usize] = on;
        renderer.option.flags[sys::mjtVisFlag__mjVIS_CONTACTFORCE as usize] = on;
        Ok(renderer)
    }

    pub fn settings(&self) -> &RenderSettings {
        &self.settings
    }

    /// The model the renderer draws (its own copy).
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The last frame [`Renderer::render`] returned.
    pub fn last_frame(&self) -> &[u8] {
        &self.rgb
    }

    /// The OpenGL camera of the last frame (eye position, axes and frustum), the average of
    /// MuJoCo's two stereo cameras.
    pub fn gl_camera(&self) -> sys::mjvGLCamera {
        // SAFETY: the scene holds two valid GL cameras once mjv_makeScene has run.
        unsafe { sys::mjv_averageCamera(&self.scene.camera[0], &self.scene.camera[1]) }
    }

    /// Draws `data` (a state of a model of the same shape as the renderer's, such as the env
    /// model it was made from) with two columns of text in the top-left corner (`labels` and
    /// `values`, lines split by `\n`; both empty for none), and returns the frame: RGB, 3
    /// bytes a pixel, rows from the top.
    pub fn render(
        &mut self,
        data: &Data,
        labels: &str,
        values: &str,
    ) -> Result<&[u8], RenderError> {
        let labels_c = CString::new(labels).map_err(|_| RenderError::Overlay)?;
        let values_c = CString::new(values).map_err(|_| RenderError::Overlay)?;
        self.gl.make_current()?;
        self.data.copy_from(&self.model, data);
        let (w, h) = (self.settings.width as usize, self.settings.height as usize);
        let viewport = sys::mjrRect {
            left: 0,
            bottom: 0,
            width: w as c_int,
            height: h as c_int,
        };
        // SAFETY: model, data, option, perturb, camera and scene are valid and ours; the
        // renderer's GL context is current on this thread (the type is not Send); rgb holds
        // exactly w*h*3 bytes for the viewport read back.
        unsafe {
            sys::mjv_updateScene(
                self.model.as_ptr(),
                self.data.as_mut_ptr(),
                &self.option,
                &self.perturb,
                &mut self.camera,
                sys::mjtCatBit__mjCAT_ALL as c_int,
                &mut *self.scene,
            );
            sys::mjr_render(viewport, &mut *self.scene, &*self.context);
            if !labels.is_empty() || !values.is_empty() {
                sys::mjr_overlay(
                    sys::mjtFont__mjFONT_NORMAL as c_int,
                    sys::mjtGridPos__mjGRID_TOPLEFT as c_int,
                    viewport,
                    labels_c.as_ptr(),
                    values_c.as_ptr(),
                    &*self.context,
                );
            }
            sys::mjr_readPixels(
                self.rgb.as_mut_ptr(),
                std::ptr::null_mut(),
                viewport,
                &*self.context,
            );
        }
        flip_rows(&mut self.rgb, w * 3);
        Ok(&self.rgb)
    }
}

/// A font for the frame's width: MuJoCo's 150 % font from 1100 pixels wide, its 100 % font
/// below.
fn font_scale(width: u32) -> sys::mjtFontScale {
    if width >= 1100 {
        sys::mjtFontScale__mjFONTSCALE_150
    } else {
        sys::mjtFontScale__mjFONTSCALE_100
    }
}

/// OpenGL reads rows from the bottom; images store them from the top.
fn flip_rows(pixels: &mut [u8], row_bytes: usize) {
    let rows = pixels.len() / row_bytes;
    for r in 0..rows / 2 {
        let (top, bottom) = pixels.split_at_mut((rows - 1 - r) * row_bytes);
        top[r * row_bytes..(r + 1) * row_bytes].swap_with_slice(&mut bottom[..row_bytes]);
    }
}

impl Drop for Renderer {
    fn drop(&mut self) {
        let _ = self.gl.make_current();
        // SAFETY: both were made by this renderer and are freed once, here, while its GL
        // context (dropped after this) is current.
        unsafe {
            sys::mjr_freeContext(&mut *self.context);
            sys::mjv_freeScene(&mut *self.scene);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::flip_rows;

    #[test]
    fn rows_flip_top_to_bottom() {
        let mut p = vec![1, 1, 2, 2, 3, 3];
        flip_rows(&mut p, 2);
        assert_eq!(p, vec![3, 3, 2, 2, 1, 1]);
        let mut q = vec![1, 2, 3, 4];
        flip_rows(&mut q, 2);
        assert_eq!(q, vec![3, 4, 1, 2]);
    }
}
