use std::path::Path;

use super::VideoError;

/// A video container, chosen by the output's extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VideoFormat {
    /// H.264 in an MP4 container.
    Mp4,
    /// Animated GIF (256 colours a frame), for READMEs.
    Gif,
}

impl VideoFormat {
    /// `.mp4` or `.gif` (any case); anything else is refused.
    pub fn from_path(path: &Path) -> Result<VideoFormat, VideoError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .unwrap_or("")
            .to_ascii_lowercase();
        match ext.as_str() {
            "mp4" => Ok(VideoFormat::Mp4),
            "gif" => Ok(VideoFormat::Gif),
            _ => Err(VideoError::UnknownFormat {
                path: path.to_path_buf(),
                ext,
            }),
        }
    }

    pub fn extension(self) -> &'static str {
        match self {
            VideoFormat::Mp4 => "mp4",
            VideoFormat::Gif => "gif",
        }
    }
}

/// Frame size in pixels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct VideoSize {
    pub width: u32,
    pub height: u32,
}

impl Default for VideoSize {
    fn default() -> Self {
        VideoSize {
            width: 1280,
            height: 720,
        }
    }
}

/// Parses `WxH` (both even, 16 to 8192: H.264's 4:2:0 chroma needs even sizes).
pub fn parse_size(s: &str) -> Result<VideoSize, String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("expected WIDTHxHEIGHT, such as 1280x720, got {s:?}"))?;
    let parse = |v: &str| {
        v.trim()
            .parse::<u32>()
            .map_err(|e| format!("{v:?} in {s:?}: {e}"))
    };
    let size = VideoSize {
        width: parse(w)?,
        height: parse(h)?,
    };
    for v in [size.width, size.height] {
        if !(16..=8192).contains(&v) || v % 2 != 0 {
            return Err(format!(
                "{s:?}: width and height must be even and between 16 and 8192"
            ));
        }
    }
    Ok(size)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_come_from_the_extension() {
        assert_eq!(
            VideoFormat::from_path(Path::new("a/b.MP4")).unwrap(),
            VideoFormat::Mp4
        );
        assert_eq!(
            VideoFormat::from_path(Path::new("b.gif")).unwrap(),
            VideoFormat::Gif
        );
        let e = VideoFormat::from_path(Path::new("c.avi")).unwrap_err();
        assert!(e.to_string().contains("c.avi") && e.to_string().contains(".mp4"));
        assert!(VideoFormat::from_path(Path::new("noext")).is_err());
    }

    #[test]
    fn sizes_parse_and_must_be_even() {
        assert_eq!(
            parse_size("1280x720"),
            Ok(VideoSize {
                width: 1280,
                height: 720
            })
        );
        assert!(parse_size("641x480").is_err());
        assert!(parse_size("8x8").is_err());
        assert!(parse_size("1280").is_err());
        assert!(parse_size("ax2").is_err());
    }
}
