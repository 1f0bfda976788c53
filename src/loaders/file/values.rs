//! The value shapes a scene file's keys take that serde cannot say in one
//! type: a fixed-length list that refuses other lengths, and "a number or
//! a list" (colours, scales, light positions, term lists).
//!
//! Each is read in one pass by a visitor of its own. serde's
//! `#[serde(untagged)]`, which said the same in a line, copies every value
//! into an intermediate tree first and builds an error message for each
//! variant that does not match; with two such keys on every object it was
//! a measurable part of loading a scene of many objects
//! (docs/performance.md, "Many objects"). The messages are the ones the
//! untagged enums gave (the tests below hold them).

use std::fmt;
use std::marker::PhantomData;

use glam::{Vec3, Vec4};
use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};
use serde::Deserialize;

/// A fixed-length array that refuses a list of another length: serde's own
/// array impls stop reading after N elements, so `size = [64, 64, 64]` or
/// `eye = [0, 0, 3, 1]` would lose their extra numbers silently. Every
/// element is read (so a wrong element is named before a wrong length),
/// without collecting them on the heap.
pub(super) fn exact<'de, D, T, const N: usize>(d: D) -> Result<[T; N], D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de> + Copy + Default,
{
    struct Length(usize);
    impl de::Expected for Length {
        fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            write!(f, "a list of {}", self.0)
        }
    }
    struct Exact<T, const N: usize>(PhantomData<T>);
    impl<'de, T: Deserialize<'de> + Copy + Default, const N: usize> Visitor<'de> for Exact<T, N> {
        type Value = [T; N];
        fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            f.write_str("a sequence")
        }
        fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<[T; N], A::Error> {
            let mut values = [T::default(); N];
            let mut n = 0;
            while let Some(value) = seq.next_element::<T>()? {
                if let Some(slot) = values.get_mut(n) {
                    *slot = value;
                }
                n += 1;
            }
            if n == N {
                Ok(values)
            } else {
                Err(de::Error::invalid_length(n, &Length(N)))
            }
        }
    }
    d.deserialize_seq(Exact::<T, N>(PhantomData))
}

/// [`exact`] for an optional key.
pub(super) fn exact_opt<'de, D, T, const N: usize>(d: D) -> Result<Option<[T; N]>, D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de> + Copy + Default,
{
    exact(d).map(Some)
}

/// The longest list a "number or list" key takes (an RGBA background, a
/// homogeneous position).
const MAX_LIST: usize = 4;

/// What a "number or list" key held.
enum Numbers {
    One(f32),
    List([f32; MAX_LIST], usize),
}

impl Numbers {
    /// The list, if it has exactly `N` numbers.
    fn list<const N: usize>(&self) -> Option<[f32; N]> {
        match *self {
            Numbers::List(values, n) if n == N => values[..N].try_into().ok(),
            _ => None,
        }
    }
}

/// Reads one number or a list of up to [`MAX_LIST`] numbers; anything else
/// is the error `expecting`, as an untagged enum of the shapes said it.
fn numbers<'de, D: Deserializer<'de>>(d: D, expecting: &'static str) -> Result<Numbers, D::Error> {
    struct NumbersVisitor(&'static str);
    impl NumbersVisitor {
        fn refuse<E: de::Error>(&self) -> E {
            E::custom(self.0)
        }
    }
    impl<'de> Visitor<'de> for NumbersVisitor {
        type Value = Numbers;
        fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            f.write_str(self.0)
        }
        fn visit_f64<E: de::Error>(self, v: f64) -> Result<Numbers, E> {
            Ok(Numbers::One(v as f32))
        }
        fn visit_i64<E: de::Error>(self, v: i64) -> Result<Numbers, E> {
            Ok(Numbers::One(v as f32))
        }
        fn visit_u64<E: de::Error>(self, v: u64) -> Result<Numbers, E> {
            Ok(Numbers::One(v as f32))
        }
        fn visit_bool<E: de::Error>(self, _: bool) -> Result<Numbers, E> {
            Err(self.refuse())
        }
        fn visit_str<E: de::Error>(self, _: &str) -> Result<Numbers, E> {
            Err(self.refuse())
        }
        fn visit_map<A: MapAccess<'de>>(self, _: A) -> Result<Numbers, A::Error> {
            Err(self.refuse())
        }
        fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Numbers, A::Error> {
            let mut values = [0.0; MAX_LIST];
            let mut n = 0;
            loop {
                match seq.next_element::<f32>() {
                    Ok(Some(v)) if n < MAX_LIST => values[n] = v,
                    Ok(None) => return Ok(Numbers::List(values, n)),
                    Ok(Some(_)) | Err(_) => return Err(self.refuse()),
                }
                n += 1;
            }
        }
    }
    d.deserialize_any(NumbersVisitor(expecting))
}

/// A colour: one grey level or red, green, blue.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Colour {
    Grey(f32),
    Rgb([f32; 3]),
}

impl Colour {
    /// Red, green, blue.
    pub(super) fn rgb(self) -> Vec3 {
        match self {
            Colour::Grey(g) => Vec3::splat(g),
            Colour::Rgb(c) => Vec3::from(c),
        }
    }
}

impl<'de> Deserialize<'de> for Colour {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        const EXPECTING: &str = "a colour: a number or [red, green, blue]";
        match numbers(d, EXPECTING)? {
            Numbers::One(g) => Ok(Colour::Grey(g)),
            list => list
                .list()
                .map(Colour::Rgb)
                .ok_or_else(|| de::Error::custom(EXPECTING)),
        }
    }
}

/// A background: grey, RGB or RGBA.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Background {
    Grey(f32),
    Rgb([f32; 3]),
    Rgba([f32; 4]),
}

impl<'de> Deserialize<'de> for Background {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        const EXPECTING: &str =
            "a colour: a number, [red, green, blue] or [red, green, blue, alpha]";
        let value = numbers(d, EXPECTING)?;
        match value {
            Numbers::One(g) => Ok(Background::Grey(g)),
            _ => value
                .list()
                .map(Background::Rgb)
                .or_else(|| value.list().map(Background::Rgba))
                .ok_or_else(|| de::Error::custom(EXPECTING)),
        }
    }
}

/// A uniform or per-axis scale.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Scale {
    Uniform(f32),
    Axes([f32; 3]),
}

impl<'de> Deserialize<'de> for Scale {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        const EXPECTING: &str = "a scale: a number or [x, y, z]";
        match numbers(d, EXPECTING)? {
            Numbers::One(s) => Ok(Scale::Uniform(s)),
            list => list
                .list()
                .map(Scale::Axes)
                .ok_or_else(|| de::Error::custom(EXPECTING)),
        }
    }
}

/// A texture's 2D scale: uniform or per axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Scale2 {
    Uniform(f32),
    Axes([f32; 2]),
}

impl<'de> Deserialize<'de> for Scale2 {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        const EXPECTING: &str = "a scale: a number or [u, v]";
        match numbers(d, EXPECTING)? {
            Numbers::One(s) => Ok(Scale2::Uniform(s)),
            list => list
                .list()
                .map(Scale2::Axes)
                .ok_or_else(|| de::Error::custom(EXPECTING)),
        }
    }
}

/// A light position: a point, or homogeneous as `glLightfv(GL_POSITION)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum LightPosition {
    Point([f32; 3]),
    Homogeneous([f32; 4]),
}

impl LightPosition {
    /// The position as `glLightfv(GL_POSITION)` takes it.
    pub(super) fn homogeneous(self) -> Vec4 {
        match self {
            LightPosition::Point(p) => Vec3::from(p).extend(1.0),
            LightPosition::Homogeneous(p) => Vec4::from(p),
        }
    }
}

impl<'de> Deserialize<'de> for LightPosition {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        const EXPECTING: &str = "a position: [x, y, z] or [x, y, z, w]";
        let value = numbers(d, EXPECTING)?;
        value
            .list()
            .map(LightPosition::Point)
            .or_else(|| value.list().map(LightPosition::Homogeneous))
            .ok_or_else(|| de::Error::custom(EXPECTING))
    }
}

/// `components = "all"` or a list of term names.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum ComponentList {
    One(String),
    Many(Vec<String>),
}

impl<'de> Deserialize<'de> for ComponentList {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        const EXPECTING: &str =
            "\"all\" or a list of \"ambient\", \"diffuse\", \"specular\", \"emission\"";
        struct Terms;
        impl<'de> Visitor<'de> for Terms {
            type Value = ComponentList;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(EXPECTING)
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<ComponentList, E> {
                Ok(ComponentList::One(v.to_owned()))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<ComponentList, A::Error> {
                let mut terms = Vec::new();
                loop {
                    match seq.next_element::<String>() {
                        Ok(Some(term)) => terms.push(term),
                        Ok(None) => return Ok(ComponentList::Many(terms)),
                        Err(_) => return Err(de::Error::custom(EXPECTING)),
                    }
                }
            }
            fn visit_bool<E: de::Error>(self, _: bool) -> Result<ComponentList, E> {
                Err(E::custom(EXPECTING))
            }
            fn visit_i64<E: de::Error>(self, _: i64) -> Result<ComponentList, E> {
                Err(E::custom(EXPECTING))
            }
            fn visit_u64<E: de::Error>(self, _: u64) -> Result<ComponentList, E> {
                Err(E::custom(EXPECTING))
            }
            fn visit_f64<E: de::Error>(self, _: f64) -> Result<ComponentList, E> {
                Err(E::custom(EXPECTING))
            }
            fn visit_map<A: MapAccess<'de>>(self, _: A) -> Result<ComponentList, A::Error> {
                Err(de::Error::custom(EXPECTING))
            }
        }
        d.deserialize_any(Terms)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, Deserialize)]
    struct Keys {
        colour: Option<Colour>,
        background: Option<Background>,
        position: Option<LightPosition>,
        components: Option<ComponentList>,
        #[serde(default, deserialize_with = "exact_opt")]
        eye: Option<[f32; 3]>,
    }

    fn keys(text: &str) -> Result<Keys, String> {
        toml::from_str(text).map_err(|e| e.message().to_string())
    }

    #[test]
    fn numbers_and_lists_of_the_right_length_are_read() {
        let k = keys(
            "colour = 1\nbackground = [0.1, 0.2, 0.3, 0.5]\nposition = [1, 2, 3]\n\
             components = [\"ambient\"]\neye = [0, 0.5, 3]",
        )
        .unwrap();
        assert_eq!(k.colour, Some(Colour::Grey(1.0)));
        assert_eq!(k.background, Some(Background::Rgba([0.1, 0.2, 0.3, 0.5])));
        assert_eq!(k.position, Some(LightPosition::Point([1.0, 2.0, 3.0])));
        assert_eq!(
            k.components,
            Some(ComponentList::Many(vec!["ambient".into()]))
        );
        assert_eq!(k.eye, Some([0.0, 0.5, 3.0]));
        let k = keys("colour = [0.25, 0.5, 1]\nbackground = 0.5\nposition = [1, 2, 3, 0]").unwrap();
        assert_eq!(k.colour, Some(Colour::Rgb([0.25, 0.5, 1.0])));
        assert_eq!(k.background, Some(Background::Grey(0.5)));
        assert_eq!(
            k.position,
            Some(LightPosition::Homogeneous([1.0, 2.0, 3.0, 0.0]))
        );
    }

    #[test]
    fn other_shapes_are_refused_with_what_was_expected() {
        let colour = "a colour: a number or [red, green, blue]";
        for bad in [
            "[1, 2]",
            "[1, 2, 3, 4]",
            "[1, 2, 3, 4, 5]",
            "\"red\"",
            "true",
            "[1, \"a\", 3]",
            "[]",
            "{ r = 1 }",
        ] {
            let message = keys(&format!("colour = {bad}")).unwrap_err();
            assert_eq!(message, colour, "colour = {bad}");
        }
        let position = "a position: [x, y, z] or [x, y, z, w]";
        for bad in ["1", "[1, 2]", "[1, 2, 3, 4, 5]"] {
            assert_eq!(keys(&format!("position = {bad}")).unwrap_err(), position);
        }
        assert!(keys("components = 3")
            .unwrap_err()
            .starts_with("\"all\" or a list"));
        assert!(keys("components = [\"ambient\", 3]")
            .unwrap_err()
            .starts_with("\"all\" or a list"));
    }

    #[test]
    fn exact_lists_name_a_wrong_element_before_a_wrong_length() {
        assert_eq!(
            keys("eye = [1, 2]").unwrap_err(),
            "invalid length 2, expected a list of 3"
        );
        assert_eq!(
            keys("eye = [1, 2, 3, 4, 5]").unwrap_err(),
            "invalid length 5, expected a list of 3"
        );
        assert_eq!(
            keys("eye = [1, 2, 3, \"x\"]").unwrap_err(),
            "invalid type: string \"x\", expected f32"
        );
        assert_eq!(
            keys("eye = 3").unwrap_err(),
            "invalid type: integer `3`, expected a sequence"
        );
    }
}
