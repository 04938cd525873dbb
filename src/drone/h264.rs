//! openh264 with its error concealment on, and the decoder's verdict on
//! each frame kept (docs/PROTOCOL.md, "H.264", "Damaged frames").
//!
//! The `openh264` crate's `Decoder::decode` turns any non-zero decoding
//! state into an error and drops the picture that came with it, and it
//! opens the decoder with concealment off. A damaged frame then yields
//! nothing, and every P frame after it refers to a picture that does not
//! exist. Here the decoder conceals (what a frame lacks is copied from the
//! previous picture), and `decode`
//! returns both the picture and the state, so the caller can use the
//! picture and mark it. (A frame whose only slice breaks gives no picture
//! even so: openh264 conceals only frames with some macroblocks decoded;
//! `VideoDecoder` repeats the last picture for it.) This file holds the only `unsafe` code of the
//! protocol side: one call into openh264 and the reading of its planes.

use openh264::decoder::Decoder;
use openh264_sys2::{
    dsFramePending, SBufferInfo, DECODER_OPTION_ERROR_CON_IDC,
    DECODER_OPTION_NUM_OF_FRAMES_REMAINING_IN_BUFFER, DECODING_STATE, ERROR_CON_IDC,
    ERROR_CON_SLICE_COPY_CROSS_IDR,
};
use std::ptr::{addr_of_mut, null_mut};

/// The concealment openh264 applies: the macroblocks a frame lacks are
/// copied from the previous picture, also when that picture is from before
/// an IDR that was lost. Chosen by measure (tests/damage.rs,
/// docs/PROTOCOL.md): of openh264's eight modes it keeps the most of the
/// pictures FFmpeg decodes from the damaged recordings (with the copy along
/// motion vectors, mode 6, it ties, 0.00003 dB behind), and the modes that
/// freeze or copy whole frames keep fewer.
pub const CONCEALMENT: ERROR_CON_IDC = ERROR_CON_SLICE_COPY_CROSS_IDR;

/// A decoded picture's planes as openh264 holds them (strided, coded size).
pub struct Planes {
    /// Coded width and height.
    pub size: (usize, usize),
    /// Strides of the luma and of each chroma plane.
    pub strides: (usize, usize),
    /// Luma, `strides.0 * size.1` bytes.
    pub y: Vec<u8>,
    /// Chroma, `strides.1 * size.1 / 2` bytes each.
    pub u: Vec<u8>,
    /// See `u`.
    pub v: Vec<u8>,
}

/// What openh264 made of one frame.
pub struct Outcome {
    /// The decoding state's flags (openh264's `DECODING_STATE`): 0 when the
    /// frame decoded whole from intact references.
    pub state: DECODING_STATE,
    /// The picture, concealed or not, when the frame gave one.
    pub planes: Option<Planes>,
}

impl Outcome {
    /// Whether the decoder reported damage: a broken bitstream, a lost
    /// reference, missing parameter sets, a concealed area. A frame merely
    /// pending (held for output later) is not damage.
    pub fn damaged(&self) -> bool {
        self.state & !dsFramePending != 0
    }
}

/// Opens openh264 with concealment on.
pub fn open() -> Result<Decoder, String> {
    open_with(CONCEALMENT)
}

/// Opens openh264 with concealment `mode` (openh264's `ERROR_CON_IDC`:
/// 0 off, 1 to 7 its modes), to compare them.
pub fn open_with(mode: ERROR_CON_IDC) -> Result<Decoder, String> {
    let mut d = Decoder::new().map_err(|e| e.to_string())?;
    let mut mode = mode;
    // SAFETY: the option takes a pointer to an int, which lives for the call.
    let r = unsafe {
        d.raw_api()
            .set_option(DECODER_OPTION_ERROR_CON_IDC, addr_of_mut!(mode).cast())
    };
    if r != 0 {
        return Err(format!("openh264 refused the concealment option ({r})"));
    }
    Ok(d)
}

/// Decodes one Annex-B payload: the state and the picture it gave (a
/// picture held back is flushed out, as the crate's own `decode` does).
pub fn decode(d: &mut Decoder, payload: &[u8]) -> Result<Outcome, String> {
    let len = i32::try_from(payload.len())
        .map_err(|_| format!("{} bytes: too long for openh264", payload.len()))?;
    let mut dst = [null_mut::<u8>(); 3];
    let mut info = SBufferInfo::default();
    // SAFETY: openh264 reads `len` bytes of `payload` and writes the three
    // plane pointers and the buffer description, all of which outlive it.
    let mut state = unsafe {
        d.raw_api()
            .decode_frame_no_delay(payload.as_ptr(), len, dst.as_mut_ptr(), &mut info)
    };
    if info.iBufferStatus != 1 && held(d) > 0 {
        dst = [null_mut::<u8>(); 3];
        info = SBufferInfo::default();
        // SAFETY: as above, with no input.
        state |= unsafe { d.raw_api().flush_frame(dst.as_mut_ptr(), &mut info) };
    }
    let planes = if info.iBufferStatus == 1 {
        // SAFETY: with a buffer status of 1 the pointers, when not null,
        // hold planes of the described size and strides until the next call.
        unsafe { copy_planes(&dst, &info) }
    } else {
        None
    };
    Ok(Outcome { state, planes })
}

/// Frames openh264 holds for later output.
fn held(d: &mut Decoder) -> i32 {
    let mut n = 0i32;
    // SAFETY: the option writes one int, which lives for the call.
    let r = unsafe {
        d.raw_api().get_option(
            DECODER_OPTION_NUM_OF_FRAMES_REMAINING_IN_BUFFER,
            addr_of_mut!(n).cast(),
        )
    };
    if r == 0 {
        n
    } else {
        0
    }
}

/// Copies the planes openh264 points at.
///
/// # Safety
/// `dst` and `info` must be what a decode call that set a buffer status
/// of 1 wrote, with no openh264 call since.
unsafe fn copy_planes(dst: &[*mut u8; 3], info: &SBufferInfo) -> Option<Planes> {
    if dst.iter().any(|p| p.is_null()) {
        return None;
    }
    // SAFETY: the caller's contract; the union's system-buffer view is the
    // one openh264 fills for its own output format.
    let sys = unsafe { info.UsrData.sSystemBuffer };
    let (w, h) = (
        usize::try_from(sys.iWidth).ok()?,
        usize::try_from(sys.iHeight).ok()?,
    );
    let (sy, sc) = (
        usize::try_from(sys.iStride[0]).ok()?,
        usize::try_from(sys.iStride[1]).ok()?,
    );
    if w == 0 || h == 0 || sy < w || sc < w.div_ceil(2) {
        return None;
    }
    // SAFETY: openh264 allocates `stride * height` luma bytes and
    // `stride * height / 2` bytes per chroma plane.
    let plane = |p: *mut u8, n: usize| unsafe { std::slice::from_raw_parts(p, n).to_vec() };
    Some(Planes {
        size: (w, h),
        strides: (sy, sc),
        y: plane(dst[0], sy * h),
        u: plane(dst[1], sc * h / 2),
        v: plane(dst[2], sc * h / 2),
    })
}
