use std::io::Write;

use super::VideoSize;

/// NeuQuant's sampling factor: 1 is the best palette, 30 the fastest; 10 is the gif crate's
/// recommended balance.
const QUANTIZER_SPEED: i32 = 10;

/// An animated GIF, a 256-colour palette per frame, looping forever.
pub struct GifWriter<W: Write> {
    encoder: gif::Encoder<W>,
    size: VideoSize,
    /// Frame delay in GIF's unit of 10 ms.
    delay_cs: u16,
    /// The error the delay rounding makes, carried to the next frame so the clip keeps time.
    delay_error_cs: f64,
    frame_cs: f64,
}

impl<W: Write> GifWriter<W> {
    pub fn new(out: W, size: VideoSize, fps: u32) -> Result<GifWriter<W>, String> {
        let (w, h) = (
            u16::try_from(size.width).map_err(|_| "a GIF is at most 65535 pixels wide")?,
            u16::try_from(size.height).map_err(|_| "a GIF is at most 65535 pixels high")?,
        );
        let mut encoder = gif::Encoder::new(out, w, h, &[]).map_err(|e| e.to_string())?;
        encoder
            .set_repeat(gif::Repeat::Infinite)
            .map_err(|e| e.to_string())?;
        let frame_cs = 100.0 / fps as f64;
        Ok(GifWriter {
            encoder,
            size,
            delay_cs: 0,
            delay_error_cs: 0.0,
            frame_cs,
        })
    }

    pub fn push(&mut self, rgb: &[u8]) -> Result<(), String> {
        let (w, h) = (self.size.width as u16, self.size.height as u16);
        if rgb.len() != w as usize * h as usize * 3 {
            return Err(format!("a frame of {} bytes for {w}x{h} RGB", rgb.len()));
        }
        let mut frame = gif::Frame::from_rgb_speed(w, h, rgb, QUANTIZER_SPEED);
        let wanted = self.frame_cs + self.delay_error_cs;
        self.delay_cs = wanted.round().max(1.0) as u16;
        self.delay_error_cs = wanted - self.delay_cs as f64;
        frame.delay = self.delay_cs;
        self.encoder.write_frame(&frame).map_err(|e| e.to_string())
    }

    /// Ends the stream and hands back the output.
    pub fn finish(self) -> Result<W, String> {
        let mut out = self.encoder.into_inner().map_err(|e| e.to_string())?;
        out.flush().map_err(|e| e.to_string())?;
        Ok(out)
    }
}
