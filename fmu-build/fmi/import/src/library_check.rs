//! A shared library is checked before `dlopen`: a truncated or corrupt library would otherwise
//! be mapped past its end and kill the process with SIGBUS inside the loader.

use std::path::Path;
#[cfg(target_os = "linux")]
use std::{fs::File, io::Read};

/// Checks that `binary` is a whole ELF shared object for this machine before it is loaded:
/// the identification (64-bit, little-endian, version 1), the type (shared object) and machine,
/// and that the program and section header tables and every segment and section with file
/// content lie inside the file. A truncated library fails the last checks.
#[cfg(target_os = "linux")]
pub fn check_library(binary: &Path) -> Result<(), String> {
    #[cfg(target_arch = "x86_64")]
    const MACHINE: (u16, &str) = (62, "x86-64");
    #[cfg(target_arch = "aarch64")]
    const MACHINE: (u16, &str) = (183, "AArch64");
    let size = std::fs::metadata(binary).map_err(|e| e.to_string())?.len();
    let mut data = Vec::new();
    File::open(binary)
        .and_then(|f| f.take(size).read_to_end(&mut data))
        .map_err(|e| e.to_string())?;
    let size = data.len() as u64;
    let u16_at = |o: usize| data.get(o..o + 2).map(|b| u16::from_le_bytes([b[0], b[1]]));
    let u32_at = |o: usize| {
        data.get(o..o + 4)
            .map(|b| u32::from_le_bytes(b.try_into().expect("4 bytes")))
    };
    let u64_at = |o: u64| {
        let o = usize::try_from(o).ok()?;
        data.get(o..o.checked_add(8)?)
            .map(|b| u64::from_le_bytes(b.try_into().expect("8 bytes")))
    };
    if data.len() < 64 || &data[..4] != b"\x7fELF" {
        return Err(format!("not an ELF file ({size} bytes)"));
    }
    if data[4] != 2 || data[5] != 1 || data[6] != 1 {
        return Err("not a 64-bit little-endian ELF file of version 1".into());
    }
    if u16_at(16) != Some(3) {
        return Err("not an ELF shared object (e_type is not ET_DYN)".into());
    }
    if u16_at(18) != Some(MACHINE.0) {
        return Err(format!(
            "built for ELF machine {}, this machine is {} ({})",
            u16_at(18).unwrap_or(0),
            MACHINE.1,
            MACHINE.0
        ));
    }
    let table = |what: &str, off: u64, entsize: u16, num: u16, want: u16| -> Result<(), String> {
        if num == 0 {
            return Ok(());
        }
        if entsize != want {
            return Err(format!(
                "{what} entries of {entsize} bytes, expected {want}"
            ));
        }
        let end = u64::from(num)
            .checked_mul(u64::from(entsize))
            .and_then(|n| n.checked_add(off));
        match end {
            Some(end) if end <= size => Ok(()),
            _ => Err(format!(
                "the {what} table ({num} entries at byte {off}) runs past the end of the \
                 {size}-byte file (truncated?)"
            )),
        }
    };
    let (phoff, shoff) = (u64_at(32).unwrap_or(0), u64_at(40).unwrap_or(0));
    let (phentsize, phnum) = (u16_at(54).unwrap_or(0), u16_at(56).unwrap_or(0));
    let (shentsize, shnum) = (u16_at(58).unwrap_or(0), u16_at(60).unwrap_or(0));
    if phnum == 0 {
        return Err("no program headers".into());
    }
    table("program header", phoff, phentsize, phnum, 56)?;
    table("section header", shoff, shentsize, shnum, 64)?;
    let within = |what: &str, i: u16, off: u64, len: u64| -> Result<(), String> {
        match off.checked_add(len) {
            Some(end) if end <= size => Ok(()),
            _ => Err(format!(
                "{what} {i} ({len} bytes at byte {off}) runs past the end of the {size}-byte \
                 file (truncated?)"
            )),
        }
    };
    for i in 0..phnum {
        let h = phoff + u64::from(i) * 56;
        let offset = u64_at(h + 8).unwrap_or(u64::MAX);
        let filesz = u64_at(h + 32).unwrap_or(u64::MAX);
        within("segment", i, offset, filesz)?;
    }
    for i in 0..shnum {
        let h = shoff + u64::from(i) * 64;
        let ty = usize::try_from(h + 4).ok().and_then(u32_at).unwrap_or(0);
        const SHT_NOBITS: u32 = 8;
        if ty == SHT_NOBITS {
            continue;
        }
        let offset = u64_at(h + 24).unwrap_or(u64::MAX);
        let len = u64_at(h + 32).unwrap_or(u64::MAX);
        within("section", i, offset, len)?;
    }
    Ok(())
}

/// Other platforms load their own formats; the loader is trusted there.
#[cfg(not(target_os = "linux"))]
pub fn check_library(_binary: &Path) -> Result<(), String> {
    Ok(())
}
