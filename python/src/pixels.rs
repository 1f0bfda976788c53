//! Pixels handed to numpy without a copy.
//!
//! The stable ABI this module is built for (`abi3-py39`) has no buffer
//! protocol before Python 3.11, so a Rust object cannot lend numpy its
//! memory that way. numpy's array interface can: an object whose
//! `__array_interface__` names a data address becomes the base of the
//! array `numpy.asarray` makes from it, and numpy keeps that base alive as
//! long as any array viewing the memory does (numpy's "The array
//! interface protocol", version 3). So the image's own `Vec` is what the
//! `Image` array shows: no second megabyte per frame to allocate, fault in
//! and copy (docs/performance.md, "Python").

use pyo3::prelude::*;
use pyo3::types::PyDict;

/// RGBA or RGB bytes, rows top to bottom, owned here and viewed by numpy.
#[pyclass(module = "shadelab._native", name = "Pixels", frozen)]
pub struct Pixels {
    /// The memory numpy views. Rust never reads, writes or resizes it
    /// after [`Pixels::new`]; numpy reads and writes it through `address`
    /// only, and the `Vec` frees it when the last array viewing it is gone.
    _bytes: Vec<u8>,
    /// `_bytes`' first byte, taken from a mutable pointer so that numpy's
    /// writes through it are writes Rust allowed.
    address: usize,
    /// (height, width, channels).
    shape: (usize, usize, usize),
}

impl Pixels {
    /// `bytes` as an image of `channels` bytes per pixel. The length is the
    /// renderer's own, so a mismatch is a bug here, reported as an error
    /// rather than an array over memory that is not there.
    pub fn new(width: u32, height: u32, channels: usize, mut bytes: Vec<u8>) -> PyResult<Self> {
        let shape = (height as usize, width as usize, channels);
        if bytes.len() != shape.0 * shape.1 * shape.2 {
            return Err(pyo3::exceptions::PyRuntimeError::new_err(format!(
                "a {width}x{height} image with {channels} channels has {} bytes",
                bytes.len()
            )));
        }
        let address = bytes.as_mut_ptr() as usize;
        Ok(Pixels {
            _bytes: bytes,
            address,
            shape,
        })
    }
}

#[pymethods]
impl Pixels {
    /// numpy's array interface (version 3): shape, `uint8`, the address,
    /// writable (as the `bytearray` it replaces was).
    #[getter]
    fn __array_interface__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let interface = PyDict::new(py);
        interface.set_item("shape", self.shape)?;
        interface.set_item("typestr", "|u1")?;
        interface.set_item("data", (self.address, false))?;
        interface.set_item("version", 3)?;
        Ok(interface)
    }
}
