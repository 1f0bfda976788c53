//! Reading a long scene file's `[[object]]` tables in pieces, on as many
//! threads as the machine has, instead of as one document.
//!
//! The `toml` crate reads a document by first collecting every token of it
//! in one vector and then building a tree of every value with its span;
//! for a file of 100,000 objects that is about 0.8 GiB of memory touched
//! once, and the page faults, not the parsing, were most of the time
//! (docs/performance.md, "Many objects"). Read as pieces of a few hundred
//! objects, each piece's memory is freed and reused for the next.
//!
//! Pieces are only used where they are sure to give the tables the whole
//! file gives: where every table header after the first `[[object]]` is an
//! object's (`[[object]]`, `[object.KEY]`, `[[object.KEY]]`), so that each
//! piece is whole objects and nothing else, and where the file has no
//! multi-line strings, so that every line that looks like a header is one.
//! Anything else, and any error in any piece, reads the file whole instead,
//! which also gives the whole file's own error messages.

use std::ops::Range;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use serde::Deserialize;
use toml::Spanned;

use super::{FileTables, ObjectTable};

/// Files with fewer objects than this are read whole. Pieces pay where
/// the document tree is large; below this, reading the file takes no
/// longer than making the Vulkan instance on the other thread, and a
/// second reader only takes the core that thread runs on (2,500 objects
/// on 2 cores: 77 ms whole against 84 ms in pieces).
const MIN_OBJECTS: usize = 4096;

/// Objects per piece: large enough that a piece's thread start and merge
/// are nothing next to its parsing, small enough that its memory stays in
/// the allocator's caches.
const OBJECTS_PER_PIECE: usize = 256;

/// The most threads the pieces are shared out to.
const MAX_THREADS: usize = 8;

/// One piece: whole `[[object]]` tables and nothing else.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Piece {
    object: Vec<Spanned<ObjectTable>>,
}

/// The file's tables read in pieces, or `None` where that might not give
/// what reading it whole gives (the caller then reads it whole).
pub(super) fn parse(text: &str) -> Option<FileTables> {
    let starts = object_starts(text)?;
    if starts.len() < MIN_OBJECTS {
        return None;
    }
    let mut tables: FileTables = toml::from_str(&text[..starts[0]]).ok()?;
    if tables.object.is_some() {
        return None;
    }
    let pieces: Vec<Range<usize>> = starts
        .chunks(OBJECTS_PER_PIECE)
        .enumerate()
        .map(|(i, chunk)| {
            let end = starts
                .get((i + 1) * OBJECTS_PER_PIECE)
                .copied()
                .unwrap_or(text.len());
            chunk[0]..end
        })
        .collect();
    let parsed: Vec<Mutex<Option<Vec<Spanned<ObjectTable>>>>> =
        pieces.iter().map(|_| Mutex::new(None)).collect();
    let next = AtomicUsize::new(0);
    let failed = AtomicUsize::new(0);
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .clamp(1, MAX_THREADS)
        .min(pieces.len());
    let work = || loop {
        let i = next.fetch_add(1, Ordering::Relaxed);
        if i >= pieces.len() || failed.load(Ordering::Relaxed) > 0 {
            return;
        }
        let range = pieces[i].clone();
        match toml::from_str::<Piece>(&text[range.clone()]) {
            Ok(piece) => {
                // Spans are the piece's; the builder's messages need the
                // file's.
                let objects = piece
                    .object
                    .into_iter()
                    .map(|o| {
                        let span = o.span();
                        Spanned::new(
                            span.start + range.start..span.end + range.start,
                            o.into_inner(),
                        )
                    })
                    .collect();
                *parsed[i].lock().unwrap_or_else(|e| e.into_inner()) = Some(objects);
            }
            Err(_) => {
                failed.fetch_add(1, Ordering::Relaxed);
            }
        }
    };
    std::thread::scope(|scope| {
        for _ in 1..threads {
            scope.spawn(work);
        }
        work();
    });
    if failed.load(Ordering::Relaxed) > 0 {
        return None;
    }
    let mut objects = Vec::with_capacity(starts.len());
    for piece in parsed {
        objects.append(&mut piece.into_inner().unwrap_or_else(|e| e.into_inner())?);
    }
    tables.object = Some(objects);
    Some(tables)
}

/// Where each `[[object]]` header line starts, or `None` where the file
/// is not sure to be whole objects after the first one (see the module's
/// comment).
fn object_starts(text: &str) -> Option<Vec<usize>> {
    if text.contains("\"\"\"") || text.contains("'''") {
        return None;
    }
    let mut starts = Vec::new();
    let mut at = 0;
    for line in text.split_inclusive('\n') {
        let header = line.trim_start();
        if header.starts_with('[') {
            if let Some(rest) = header.strip_prefix("[[object]]") {
                let rest = rest.trim();
                if !(rest.is_empty() || rest.starts_with('#')) {
                    return None;
                }
                starts.push(at);
            } else if header.starts_with("[object.") || header.starts_with("[[object.") {
                if starts.is_empty() {
                    return None;
                }
            } else if !starts.is_empty() {
                return None;
            }
        }
        at += line.len();
    }
    (!starts.is_empty()).then_some(starts)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A file of `n` objects with sub-tables, transforms and comments,
    /// after a camera and a light.
    fn many(n: usize) -> String {
        let mut text = String::from(
            "# many objects\n[camera]\neye = [0, 0, 40]\n\n[[light]]\nposition = [1, 2, 3]\n\n",
        );
        for i in 0..n {
            let mesh = if i % 3 == 0 { "triangle" } else { "cube" };
            let x = i as f32 * 0.25;
            text.push_str(&format!("[[object]] # number {i}\nmesh = \"{mesh}\"\n"));
            if i % 5 == 0 {
                text.push_str(&format!(
                    "[[object.transform]]\ntranslate = [{x}, 0.5, 0]\n\
                     [[object.transform]]\nrotate = 30\naxis = [0, 1, 0]\n"
                ));
            } else {
                text.push_str(&format!("translate = [{x}, 0.5, 0]\n"));
            }
            if i % 2 == 0 {
                let red = i % 10;
                text.push_str(&format!(
                    "[object.material]\ndiffuse = [0.{red}, 0.5, 0.5]\n"
                ));
            }
            text.push('\n');
        }
        text
    }

    fn whole(text: &str) -> FileTables {
        toml::from_str(text).unwrap()
    }

    /// The objects' spans and contents, and the rest of the tables.
    fn summary(t: &FileTables) -> (Vec<(Range<usize>, String)>, String) {
        let objects = t
            .object
            .iter()
            .flatten()
            .map(|o| (o.span(), format!("{:?}", o.get_ref())))
            .collect();
        let rest = format!(
            "{:?} {:?} {:?}",
            t.camera
                .as_ref()
                .map(|c| (c.span(), format!("{:?}", c.get_ref()))),
            t.light
                .as_ref()
                .map(|l| l.iter().map(|l| l.span()).collect::<Vec<_>>()),
            t.image
        );
        (objects, rest)
    }

    #[test]
    fn pieces_give_the_tables_and_spans_of_the_whole_file() {
        for n in [MIN_OBJECTS, 3 * OBJECTS_PER_PIECE + MIN_OBJECTS + 7] {
            let text = many(n);
            let pieces = parse(&text).expect("read in pieces");
            assert_eq!(pieces.object.as_ref().map(Vec::len), Some(n));
            assert_eq!(summary(&pieces), summary(&whole(&text)), "{n} objects");
        }
    }

    #[test]
    fn files_pieces_might_read_differently_are_left_whole() {
        let text = many(MIN_OBJECTS);
        assert!(parse(&many(MIN_OBJECTS - 1)).is_none(), "too few objects");
        for (what, changed) in [
            (
                "a table after the objects",
                format!("{text}[image]\nsize = [8, 8]\n"),
            ),
            (
                "a light between objects",
                text.replacen("[[object]] # number 9\n", "[[light]]\n[[object]]\n", 1),
            ),
            (
                "a multi-line string",
                text.replacen("mesh = \"cube\"", "mesh = \"\"\"cube\"\"\"", 1),
            ),
            (
                "a header with spaces",
                text.replacen("[[object]] # number 5\n", "[[ object ]]\n", 1),
            ),
            (
                "a sub-table before any object",
                text.replacen("[camera]", "[object.material]", 1),
            ),
            (
                "a syntax error in one piece",
                text.replacen("translate = [2.75,", "translate = [2.75,,", 1),
            ),
            (
                "an unknown key in one piece",
                text.replacen("mesh = \"cube\"", "mesh = \"cube\"\nmesh2 = 1", 1),
            ),
            (
                "an array value on lines of its own",
                text.replacen(
                    "translate = [2.75, 0.5, 0]",
                    "translate = [\n[2.75], 0.5, 0]",
                    1,
                ),
            ),
        ] {
            assert_ne!(changed, text, "{what}: the test did not change the file");
            assert!(parse(&changed).is_none(), "{what}");
        }
    }

    #[test]
    fn a_problem_in_a_late_object_names_the_line_reading_it_whole_names() {
        let bad = |n: usize| {
            let text = many(n).replacen(
                "mesh = \"cube\"\ntranslate = [250.25,",
                "mesh = \"no-such-mesh\"\ntranslate = [250.25,",
                1,
            );
            let framing = super::super::FramingOptions::default();
            let path = std::path::Path::new("many.toml");
            match super::super::parse(&text, path, None, &framing) {
                Ok(_) => panic!("{n} objects: the unknown mesh was accepted"),
                Err(e) => e.to_string(),
            }
        };
        // Object 1,001 is in both files; only the longer is read in pieces.
        assert!(parse(&many(MIN_OBJECTS - 1)).is_none());
        let (whole, pieces) = (bad(MIN_OBJECTS - 1), bad(4 * MIN_OBJECTS));
        assert!(whole.contains("no-such-mesh"), "{whole}");
        assert_eq!(pieces, whole);
    }
}
