//! FMU states: in memory a tagged clone of the instance core; serialized a versioned,
//! checksummed byte image that names the GUID it belongs to.

use crate::instance::{rejected, Core, Outcome};
use crate::types::fmi2FMUstate;
use crate::Model;
use sha2::{Digest, Sha256};

/// Tag at the start of every in-memory state, so that a foreign or freed pointer handed back
/// by an importer is refused instead of being read as a model.
const LIVE: u64 = 0x5341_5346_4d55_5354; // "SASFMUST"
const FREED: u64 = 0xdead_dead_dead_dead;

#[repr(C)]
pub struct Snapshot<M> {
    tag: u64,
    model_identifier: &'static str,
    pub core: Core<M>,
}

pub fn store<M: Model>(target: *mut fmi2FMUstate, core: &Core<M>) -> Outcome {
    if target.is_null() {
        return Err(rejected("FMU state: the pointer to the state is NULL"));
    }
    // SAFETY: checked non-NULL; the importer passes a pointer to its fmi2FMUstate variable.
    let slot = unsafe { &mut *target };
    if !slot.is_null() {
        // FMI 2.0: a non-NULL *FMUstate is a state of ours to be overwritten in place.
        let existing: &mut Snapshot<M> = borrow_mut(*slot)?;
        existing.core = core.clone();
        return Ok(());
    }
    let snapshot = Box::new(Snapshot {
        tag: LIVE,
        model_identifier: M::MODEL_IDENTIFIER,
        core: core.clone(),
    });
    *slot = Box::into_raw(snapshot).cast();
    Ok(())
}

fn check<M: Model>(state: fmi2FMUstate) -> Outcome<*mut Snapshot<M>> {
    if state.is_null() {
        return Err(rejected("FMU state is NULL"));
    }
    let snapshot = state.cast::<Snapshot<M>>();
    // SAFETY: every state we hand out starts with the tag; reading the first word of a
    // pointer the importer claims is ours is the best check available across a C ABI.
    let (tag, identifier) = unsafe { ((*snapshot).tag, (*snapshot).model_identifier) };
    if tag != LIVE {
        return Err(rejected(
            "FMU state was not created by this FMU or has been freed",
        ));
    }
    if identifier != M::MODEL_IDENTIFIER {
        return Err(rejected(format!(
            "FMU state belongs to {identifier}, not {}",
            M::MODEL_IDENTIFIER
        )));
    }
    Ok(snapshot)
}

pub fn borrow<'a, M: Model>(state: fmi2FMUstate) -> Outcome<&'a Snapshot<M>> {
    // SAFETY: `check` verified the tag and model of a state we allocated.
    check::<M>(state).map(|p| unsafe { &*p })
}

fn borrow_mut<'a, M: Model>(state: fmi2FMUstate) -> Outcome<&'a mut Snapshot<M>> {
    // SAFETY: as in `borrow`.
    check::<M>(state).map(|p| unsafe { &mut *p })
}

pub fn free<M: Model>(target: *mut fmi2FMUstate) -> Outcome {
    if target.is_null() {
        return Ok(());
    }
    // SAFETY: non-NULL pointer to the importer's fmi2FMUstate variable.
    let slot = unsafe { &mut *target };
    if slot.is_null() {
        return Ok(());
    }
    let snapshot = check::<M>(*slot)?;
    // SAFETY: allocated by `store` through Box::into_raw; the tag is spoiled before the
    // memory is released so that a second free of the same pointer is more likely caught.
    unsafe {
        (*snapshot).tag = FREED;
        drop(Box::from_raw(snapshot));
    }
    *slot = std::ptr::null_mut();
    Ok(())
}

const MAGIC: &[u8; 8] = b"SASFMUS1";
/// Bump when the layout of `Core` or of any model changes incompatibly.
// 2: the plants' snapshots gained the element states of the last derivative, split Wk
// filter modes and shared tyre-metric windows (issue 14).
// 3: the road's harmonics keep their value at the start of the road (its lead-in value).
const FORMAT_VERSION: u32 = 3;
const DIGEST_LEN: usize = 16;

/// Layout: MAGIC, format version (u32 LE), GUID length (u32 LE), GUID bytes, payload
/// length (u64 LE), postcard payload, first 16 bytes of SHA-256 over all that precedes.
pub fn serialize<M: Model>(guid: &str, core: &Core<M>) -> Outcome<Vec<u8>> {
    let payload = postcard::to_allocvec(core)
        .map_err(|e| rejected(format!("FMU state could not be serialized: {e}")))?;
    let mut out = Vec::with_capacity(payload.len() + guid.len() + 48);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&(guid.len() as u32).to_le_bytes());
    out.extend_from_slice(guid.as_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&payload);
    let digest = Sha256::digest(&out);
    out.extend_from_slice(&digest[..DIGEST_LEN]);
    Ok(out)
}

pub fn deserialize<M: Model>(guid: &str, bytes: &[u8]) -> Outcome<Core<M>> {
    let bad = |why: &str| rejected(format!("serialized FMU state refused: {why}"));
    if bytes.len() < MAGIC.len() + 4 + 4 + 8 + DIGEST_LEN {
        return Err(bad(&format!("{} bytes is too short", bytes.len())));
    }
    let (body, digest) = bytes.split_at(bytes.len() - DIGEST_LEN);
    if body[..MAGIC.len()] != MAGIC[..] {
        return Err(bad("not a state of this FMU family (wrong magic)"));
    }
    let mut pos = MAGIC.len();
    let mut take = |n: usize| -> Outcome<&[u8]> {
        let s = body.get(pos..pos + n).ok_or_else(|| bad("truncated"))?;
        pos += n;
        Ok(s)
    };
    let version = u32::from_le_bytes(take(4)?.try_into().unwrap_or_default());
    if version != FORMAT_VERSION {
        return Err(bad(&format!(
            "format version {version}, this FMU reads version {FORMAT_VERSION}"
        )));
    }
    let guid_len = u32::from_le_bytes(take(4)?.try_into().unwrap_or_default()) as usize;
    let their_guid = take(guid_len)?;
    if their_guid != guid.as_bytes() {
        return Err(bad(&format!(
            "saved by a different FMU interface (GUID {}, this is {guid})",
            String::from_utf8_lossy(their_guid)
        )));
    }
    let payload_len = u64::from_le_bytes(take(8)?.try_into().unwrap_or_default()) as usize;
    let payload = take(payload_len)?;
    if pos != body.len() {
        return Err(bad("size does not match its header"));
    }
    if Sha256::digest(body)[..DIGEST_LEN] != *digest {
        return Err(bad("checksum mismatch (corrupted buffer)"));
    }
    postcard::from_bytes(payload).map_err(|e| bad(&format!("payload does not decode: {e}")))
}
