use std::io::{Seek, Write};

use openh264::OpenH264API;
use openh264::encoder::{
    BitRate, Encoder, EncoderConfig, FrameRate, FrameType, IntraFramePeriod, RateControlMode,
};
use openh264::formats::{RgbSliceU8, YUVBuffer};

use super::VideoSize;

/// The MP4 track's clock: ticks per frame, so that every frame lasts a whole number of ticks.
const TICKS_PER_FRAME: u32 = 1000;
/// NAL unit types (H.264, table 7-1): parameter sets go into the MP4 track header.
const NAL_SPS: u8 = 7;
const NAL_PPS: u8 = 8;

/// H.264 (OpenH264, built from source by its crate) in an MP4 container (the mp4 crate).
pub struct Mp4Writer<W: Write + Seek> {
    encoder: Encoder,
    mp4: mp4::Mp4Writer<W>,
    size: VideoSize,
    fps: u32,
    yuv: YUVBuffer,
    track_added: bool,
    /// Frames pushed so far.
    frame: u64,
    sample: Vec<u8>,
    /// The last encoded frame, written once the next one (or the end) says how long it lasts.
    pending: Option<Pending>,
}

struct Pending {
    frame: u64,
    is_sync: bool,
    bytes: Vec<u8>,
}

impl<W: Write + Seek> Mp4Writer<W> {
    pub fn new(out: W, size: VideoSize, fps: u32) -> Result<Mp4Writer<W>, String> {
        // About 0.1 bit a pixel a frame: sharp for rendered scenes, a few MB for 10 s of 720p.
        let bps = (0.1 * size.width as f64 * size.height as f64 * fps as f64) as u32;
        let config = EncoderConfig::new()
            .max_frame_rate(FrameRate::from_hz(fps as f32))
            .bitrate(BitRate::from_bps(bps.max(200_000)))
            .rate_control_mode(RateControlMode::Bitrate)
            // Holding a bitrate needs leave to skip a frame now and then; a skipped frame's
            // predecessor is shown for longer, so the clip keeps time.
            .skip_frames(true)
            .intra_frame_period(IntraFramePeriod::from_num_frames(2 * fps));
        let encoder = Encoder::with_api_config(OpenH264API::from_source(), config)
            .map_err(|e| format!("OpenH264 would not start: {e}"))?;
        let mp4_config = mp4::Mp4Config {
            major_brand: "isom".parse().expect("a four-character code"),
            minor_version: 512,
            compatible_brands: ["isom", "iso2", "avc1", "mp41"]
                .iter()
                .map(|b| b.parse().expect("a four-character code"))
                .collect(),
            timescale: fps * TICKS_PER_FRAME,
        };
        let mp4 = mp4::Mp4Writer::write_start(out, &mp4_config).map_err(|e| e.to_string())?;
        Ok(Mp4Writer {
            encoder,
            mp4,
            size,
            fps,
            yuv: YUVBuffer::new(size.width as usize, size.height as usize),
            track_added: false,
            frame: 0,
            sample: Vec::new(),
            pending: None,
        })
    }

    pub fn push(&mut self, rgb: &[u8]) -> Result<(), String> {
        let (w, h) = (self.size.width as usize, self.size.height as usize);
        if rgb.len() != w * h * 3 {
            return Err(format!("a frame of {} bytes for {w}x{h} RGB", rgb.len()));
        }
        self.yuv.read_rgb(RgbSliceU8::new(rgb, (w, h)));
        let stream = self
            .encoder
            .encode(&self.yuv)
            .map_err(|e| format!("OpenH264: {e}"))?;
        let sync = matches!(stream.frame_type(), FrameType::IDR | FrameType::I);
        let (mut sps, mut pps) = (None, None);
        self.sample.clear();
        for l in 0..stream.num_layers() {
            let layer = stream.layer(l).expect("layer index below num_layers");
            for n in 0..layer.nal_count() {
                let nal = strip_start_code(layer.nal_unit(n).expect("nal index below nal_count"));
                match nal.first().map(|b| b & 0x1f) {
                    Some(NAL_SPS) => sps = Some(nal.to_vec()),
                    Some(NAL_PPS) => pps = Some(nal.to_vec()),
                    Some(_) => {
                        // MP4 samples hold NAL units behind a 4-byte length (AVCC).
                        self.sample
                            .extend_from_slice(&(nal.len() as u32).to_be_bytes());
                        self.sample.extend_from_slice(nal);
                    }
                    None => {}
                }
            }
        }
        if !self.track_added {
            let (Some(seq_param_set), Some(pic_param_set)) = (sps, pps) else {
                return Err("the first frame came without H.264 parameter sets".into());
            };
            let track = mp4::TrackConfig {
                track_type: mp4::TrackType::Video,
                timescale: self.mp4_timescale(),
                language: "und".into(),
                media_conf: mp4::MediaConfig::AvcConfig(mp4::AvcConfig {
                    width: self.size.width as u16,
                    height: self.size.height as u16,
                    seq_param_set,
                    pic_param_set,
                }),
            };
            self.mp4.add_track(&track).map_err(|e| e.to_string())?;
            self.track_added = true;
        }
        let frame = self.frame;
        self.frame += 1;
        if self.sample.is_empty() {
            // OpenH264 skipped the frame (rate control); the previous one is shown longer.
            return Ok(());
        }
        self.write_pending(frame)?;
        self.pending = Some(Pending {
            frame,
            is_sync: sync,
            bytes: std::mem::take(&mut self.sample),
        });
        Ok(())
    }

    /// Writes the pending sample, which lasts until frame `until`.
    fn write_pending(&mut self, until: u64) -> Result<(), String> {
        let Some(p) = self.pending.take() else {
            return Ok(());
        };
        let frames = u32::try_from(until - p.frame).map_err(|_| "a frame shown too long")?;
        let sample = mp4::Mp4Sample {
            start_time: p.frame * TICKS_PER_FRAME as u64,
            duration: frames * TICKS_PER_FRAME,
            rendering_offset: 0,
            is_sync: p.is_sync,
            bytes: bytes::Bytes::from(p.bytes),
        };
        self.mp4.write_sample(1, &sample).map_err(|e| e.to_string())
    }

    fn mp4_timescale(&self) -> u32 {
        // The movie and its track share one clock.
        self.fps * TICKS_PER_FRAME
    }

    /// Ends the stream and hands back the output.
    pub fn finish(mut self) -> Result<W, String> {
        if !self.track_added {
            return Err("no frames were written".into());
        }
        self.write_pending(self.frame)?;
        self.mp4.write_end().map_err(|e| e.to_string())?;
        let mut out = self.mp4.into_writer();
        out.flush().map_err(|e| e.to_string())?;
        Ok(out)
    }
}

/// A NAL unit without its Annex-B start code (00 00 01 or 00 00 00 01).
fn strip_start_code(nal: &[u8]) -> &[u8] {
    let zeros = nal.iter().take_while(|&&b| b == 0).count();
    if zeros >= 2 && nal.get(zeros) == Some(&1) {
        &nal[zeros + 1..]
    } else {
        nal
    }
}

#[cfg(test)]
mod tests {
    use super::strip_start_code;

    #[test]
    fn start_codes_of_three_and_four_bytes_go() {
        assert_eq!(strip_start_code(&[0, 0, 0, 1, 0x67, 5]), &[0x67, 5]);
        assert_eq!(strip_start_code(&[0, 0, 1, 0x68]), &[0x68]);
        assert_eq!(strip_start_code(&[0x65, 1]), &[0x65, 1]);
    }
}
