//! The validation layer's messages: printed and counted, so a test (or
//! `--validation` on the command line) can fail when there are any.

use std::ffi::{c_void, CStr};
use std::io::Write as _;
use std::sync::atomic::{AtomicU32, Ordering};

use ash::vk;

/// Counts of validation messages. Shared through an `Arc`: the debug
/// messenger writes into it, and it outlives the instance so that messages
/// sent during device and instance destruction (leak reports) are counted.
#[derive(Debug, Default)]
pub struct ValidationCounts {
    errors: AtomicU32,
    warnings: AtomicU32,
}

impl ValidationCounts {
    /// Error messages received so far.
    pub fn errors(&self) -> u32 {
        self.errors.load(Ordering::SeqCst)
    }
    /// Warning messages received so far.
    pub fn warnings(&self) -> u32 {
        self.warnings.load(Ordering::SeqCst)
    }
    /// Errors plus warnings.
    pub fn total(&self) -> u32 {
        self.errors() + self.warnings()
    }
}

/// The messenger's settings: warnings and errors of every type.
pub(crate) fn messenger_info(
    counts: &ValidationCounts,
) -> vk::DebugUtilsMessengerCreateInfoEXT<'static> {
    vk::DebugUtilsMessengerCreateInfoEXT::default()
        .message_severity(
            vk::DebugUtilsMessageSeverityFlagsEXT::WARNING
                | vk::DebugUtilsMessageSeverityFlagsEXT::ERROR,
        )
        .message_type(
            vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
                | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE,
        )
        .pfn_user_callback(Some(on_message))
        .user_data(counts as *const ValidationCounts as *mut c_void)
}

unsafe extern "system" fn on_message(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    _types: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user_data: *mut c_void,
) -> vk::Bool32 {
    // SAFETY: user_data is the ValidationCounts registered in
    // messenger_info; the Context keeps its Arc alive until after the
    // messenger and instance are destroyed, so the pointer is valid here.
    let counts = unsafe { &*(user_data as *const ValidationCounts) };
    let error = severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::ERROR);
    if error {
        counts.errors.fetch_add(1, Ordering::SeqCst);
    } else {
        counts.warnings.fetch_add(1, Ordering::SeqCst);
    }
    // SAFETY: the layer passes a valid callback-data struct whose message,
    // when non-null, is a NUL-terminated string alive for this call.
    let message = unsafe {
        data.as_ref()
            .and_then(|d| (!d.p_message.is_null()).then(|| CStr::from_ptr(d.p_message)))
            .map(|m| m.to_string_lossy().into_owned())
            .unwrap_or_default()
    };
    // Not eprintln!: it panics on a closed stderr, and a panic cannot
    // unwind out of this callback (the process would abort).
    let _ = writeln!(
        std::io::stderr(),
        "shadelab: validation {}: {message}",
        if error { "error" } else { "warning" }
    );
    vk::FALSE
}
