//! A store-only zip writer (no compression, no zip64): enough for an autograder of a few MB,
//! and no new dependency. Per APPNOTE.TXT 6.3: a local header and the data per file, then the
//! central directory and its end record. Unix permissions go in the external attributes (so
//! `run_autograder` stays executable); every timestamp is 1980-01-01, so the same course gives
//! the same zip.

use anyhow::bail;

/// CRC-32 (IEEE 802.3, reflected, as zip uses it).
pub fn crc32(bytes: &[u8]) -> u32 {
    let mut table = [0u32; 256];
    for (i, entry) in table.iter_mut().enumerate() {
        let mut c = i as u32;
        for _ in 0..8 {
            c = if c & 1 != 0 {
                0xEDB8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
        }
        *entry = c;
    }
    !bytes.iter().fold(!0u32, |c, &b| {
        table[((c ^ b as u32) & 0xFF) as usize] ^ (c >> 8)
    })
}

/// A zip archive being written in memory.
#[derive(Default)]
pub struct ZipWriter {
    data: Vec<u8>,
    central: Vec<u8>,
    entries: u16,
}

/// DOS date of 1980-01-01 (day 1, month 1, year 0); time 00:00.
const DOS_DATE: u16 = (1 << 5) | 1;

impl ZipWriter {
    /// Adds a file at `name` (`/`-separated) with Unix permission bits `mode`.
    pub fn add(&mut self, name: &str, bytes: &[u8], mode: u32) -> anyhow::Result<()> {
        if self.entries == u16::MAX || self.data.len() + bytes.len() > u32::MAX as usize / 2 {
            bail!("the autograder zip grew too large for a zip without zip64");
        }
        let offset = self.data.len() as u32;
        let crc = crc32(bytes);
        let size = bytes.len() as u32;
        let name = name.as_bytes();
        let le16 = |v: &mut Vec<u8>, x: u16| v.extend_from_slice(&x.to_le_bytes());
        let le32 = |v: &mut Vec<u8>, x: u32| v.extend_from_slice(&x.to_le_bytes());
        // Local file header.
        let d = &mut self.data;
        le32(d, 0x0403_4b50);
        le16(d, 20); // version needed: 2.0
        le16(d, 0x0800); // flags: names are UTF-8
        le16(d, 0); // method: stored
        le16(d, 0); // time
        le16(d, DOS_DATE);
        le32(d, crc);
        le32(d, size);
        le32(d, size);
        le16(d, name.len() as u16);
        le16(d, 0); // extra length
        d.extend_from_slice(name);
        d.extend_from_slice(bytes);
        // Central directory header.
        let c = &mut self.central;
        le32(c, 0x0201_4b50);
        le16(c, (3 << 8) | 20); // made by: Unix, 2.0
        le16(c, 20);
        le16(c, 0x0800);
        le16(c, 0);
        le16(c, 0);
        le16(c, DOS_DATE);
        le32(c, crc);
        le32(c, size);
        le32(c, size);
        le16(c, name.len() as u16);
        le16(c, 0); // extra
        le16(c, 0); // comment
        le16(c, 0); // disk
        le16(c, 0); // internal attributes
        le32(c, (0o100000 | (mode & 0o7777)) << 16); // regular file, permissions
        le32(c, offset);
        c.extend_from_slice(name);
        self.entries += 1;
        Ok(())
    }

    /// The finished archive.
    pub fn finish(mut self) -> Vec<u8> {
        let offset = self.data.len() as u32;
        let size = self.central.len() as u32;
        self.data.extend_from_slice(&self.central);
        let d = &mut self.data;
        d.extend_from_slice(&0x0605_4b50u32.to_le_bytes());
        d.extend_from_slice(&[0, 0, 0, 0]); // disk numbers
        d.extend_from_slice(&self.entries.to_le_bytes());
        d.extend_from_slice(&self.entries.to_le_bytes());
        d.extend_from_slice(&size.to_le_bytes());
        d.extend_from_slice(&offset.to_le_bytes());
        d.extend_from_slice(&0u16.to_le_bytes()); // comment length
        self.data
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc32_of_the_check_string() {
        assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
        assert_eq!(crc32(b""), 0);
    }

    /// `unzip -t` (Info-ZIP) verifies every entry's CRC; `zipinfo` shows the permissions.
    #[test]
    fn unzip_accepts_the_archive() {
        let mut zip = ZipWriter::default();
        zip.add("run_autograder", b"#!/bin/sh\necho hi\n", 0o755)
            .unwrap();
        zip.add("course/a/b.txt", "héllo".as_bytes(), 0o644)
            .unwrap();
        let dir = std::env::temp_dir().join(format!("kata-zip-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("t.zip");
        std::fs::write(&path, zip.finish()).unwrap();
        let Ok(test) = std::process::Command::new("unzip")
            .arg("-t")
            .arg(&path)
            .output()
        else {
            eprintln!("skipped: no unzip on this machine");
            return;
        };
        let text = String::from_utf8_lossy(&test.stdout);
        assert!(test.status.success(), "{text}");
        assert!(text.contains("No errors detected"), "{text}");
        let info = std::process::Command::new("zipinfo")
            .arg(&path)
            .output()
            .unwrap();
        let info = String::from_utf8_lossy(&info.stdout);
        assert!(info.contains("-rwxr-xr-x"), "{info}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
