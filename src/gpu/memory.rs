//! Buffers, images and their memory, owned by a [`ResourceSet`] that
//! destroys them once, in reverse order of creation, when it is dropped.
//!
//! One allocation per resource: a frame slot or an uploaded scene makes a
//! handful, far below any device's allocation limit, so a sub-allocator
//! would add code and no speed. Host-visible memory is mapped once, when it
//! is allocated, and stays mapped until it is freed.

use ash::vk;

use super::{Context, GpuError, VkContext, FENCE_TIMEOUT_NS};

/// A Vulkan object that a [`ResourceSet`] destroys.
enum Owned {
    Buffer(vk::Buffer),
    Image(vk::Image),
    View(vk::ImageView),
    Memory(vk::DeviceMemory),
    DescriptorPool(vk::DescriptorPool),
    Sampler(vk::Sampler),
}

/// Objects that live and die together: a frame slot's target and
/// uniforms, or one uploaded scene's geometry. Everything created through
/// it is destroyed exactly once when it drops, in reverse creation order
/// (views before images), memory last, after waiting for the set's own
/// fence: the one signalled by the last submission that may use it (a
/// frame slot's, or the upload fence). Waiting for that fence alone, not
/// for the whole device, leaves the other frame in flight running. Work
/// from other submissions that uses the set must be finished by its owner
/// before the set drops.
pub(crate) struct ResourceSet {
    device: ash::Device,
    fence: vk::Fence,
    memory_properties: vk::PhysicalDeviceMemoryProperties,
    owned: Vec<Owned>,
    bytes: u64,
}

/// A buffer bound to its own memory, with the memory's flags and, for
/// host-visible memory, where it is mapped.
#[derive(Clone, Copy)]
pub(crate) struct Buffer {
    pub buffer: vk::Buffer,
    pub memory: vk::DeviceMemory,
    pub size: u64,
    pub coherent: bool,
    /// Start of the mapping of the whole allocation, for host-visible memory.
    mapped: Option<std::ptr::NonNull<u8>>,
}

// SAFETY: the mapping belongs to the ResourceSet that made the buffer and
// lives until that set drops; it is only dereferenced through the set's
// methods, which take it by reference on whichever single thread owns the
// set (the Renderer that holds it is not shared between threads).
unsafe impl Send for Buffer {}

/// An image with one view.
#[derive(Clone, Copy)]
pub(crate) struct Image {
    pub image: vk::Image,
    pub view: vk::ImageView,
}

impl ResourceSet {
    /// An empty set whose drop waits for `fence` (which must outlive the
    /// set, and be signalled or pending).
    pub fn new(ctx: &Context, fence: vk::Fence) -> Self {
        ResourceSet {
            device: ctx.device.clone(),
            fence,
            memory_properties: ctx.memory,
            owned: Vec::new(),
            bytes: 0,
        }
    }

    /// Device memory allocated through this set so far.
    pub fn bytes(&self) -> u64 {
        self.bytes
    }

    /// The index of a memory type allowed by `type_bits` with all of
    /// `required`, preferring one that also has `preferred`.
    fn memory_type(
        &self,
        type_bits: u32,
        required: vk::MemoryPropertyFlags,
        preferred: vk::MemoryPropertyFlags,
    ) -> Option<u32> {
        let types = self.memory_properties.memory_types_as_slice();
        let fits = |want: vk::MemoryPropertyFlags| {
            types
                .iter()
                .enumerate()
                .position(|(i, t)| type_bits & (1 << i) != 0 && t.property_flags.contains(want))
                .map(|i| i as u32)
        };
        fits(required | preferred).or_else(|| fits(required))
    }

    fn allocate(
        &mut self,
        requirements: vk::MemoryRequirements,
        required: vk::MemoryPropertyFlags,
        preferred: vk::MemoryPropertyFlags,
        what: &'static str,
    ) -> Result<(vk::DeviceMemory, vk::MemoryPropertyFlags), GpuError> {
        let index = self
            .memory_type(requirements.memory_type_bits, required, preferred)
            .ok_or_else(|| {
                GpuError::Unsupported(format!("no memory type with {required:?} for {what}"))
            })?;
        let info = vk::MemoryAllocateInfo::default()
            .allocation_size(requirements.size)
            .memory_type_index(index);
        // SAFETY: the type index comes from this device's memory properties.
        let memory = unsafe { self.device.allocate_memory(&info, None) }.map_err(|result| {
            GpuError::OutOfMemory {
                what,
                bytes: requirements.size,
                result: result.into(),
            }
        })?;
        self.owned.push(Owned::Memory(memory));
        self.bytes += requirements.size;
        Ok((
            memory,
            self.memory_properties.memory_types[index as usize].property_flags,
        ))
    }

    /// A buffer of `size` bytes in memory with `required` (and if possible
    /// `preferred`) properties.
    pub fn buffer(
        &mut self,
        size: u64,
        usage: vk::BufferUsageFlags,
        required: vk::MemoryPropertyFlags,
        preferred: vk::MemoryPropertyFlags,
        what: &'static str,
    ) -> Result<Buffer, GpuError> {
        let info = vk::BufferCreateInfo::default()
            .size(size.max(4))
            .usage(usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE);
        // SAFETY: a valid create-info; the buffer is recorded for destruction.
        let buffer = unsafe { self.device.create_buffer(&info, None) }.call("vkCreateBuffer")?;
        self.owned.push(Owned::Buffer(buffer));
        // SAFETY: `buffer` was just created on this device.
        let requirements = unsafe { self.device.get_buffer_memory_requirements(buffer) };
        let (memory, flags) = self.allocate(requirements, required, preferred, what)?;
        // SAFETY: fresh memory of a type the buffer allows, bound once at offset 0.
        unsafe { self.device.bind_buffer_memory(buffer, memory, 0) }.call("vkBindBufferMemory")?;
        let mapped = if flags.contains(vk::MemoryPropertyFlags::HOST_VISIBLE) {
            // SAFETY: host-visible memory, mapped once for its whole life;
            // freeing it (in Drop) unmaps it.
            let ptr = unsafe {
                self.device
                    .map_memory(memory, 0, vk::WHOLE_SIZE, vk::MemoryMapFlags::empty())
            }
            .call("vkMapMemory")?;
            std::ptr::NonNull::new(ptr.cast::<u8>())
        } else {
            None
        };
        Ok(Buffer {
            buffer,
            memory,
            size,
            coherent: flags.contains(vk::MemoryPropertyFlags::HOST_COHERENT),
            mapped,
        })
    }

    /// The mapped bytes of a host-visible buffer, for the host to fill
    /// before a submission that reads them; `None` for device-only memory.
    /// Writes to non-coherent memory need [`ResourceSet::flush`] after.
    ///
    /// # Safety
    /// No submitted work that reads or writes the buffer may be pending, and
    /// no other slice of the same buffer may be alive.
    // The bytes are device memory, not data of the set, so a shared borrow
    // of the set says nothing about them; exclusivity is this unsafe fn's
    // contract instead.
    #[allow(clippy::mut_from_ref)]
    pub unsafe fn mapped_mut(&self, buffer: &Buffer) -> Option<&mut [u8]> {
        // SAFETY: the mapping covers `size` bytes and lives as long as the
        // set; exclusivity and GPU idleness are the caller's promise.
        buffer
            .mapped
            .map(|p| unsafe { std::slice::from_raw_parts_mut(p.as_ptr(), buffer.size as usize) })
    }

    /// Makes host writes to non-coherent memory visible to the device.
    pub fn flush(&self, buffer: &Buffer) -> Result<(), GpuError> {
        if buffer.coherent {
            return Ok(());
        }
        let range = vk::MappedMemoryRange::default()
            .memory(buffer.memory)
            .offset(0)
            .size(vk::WHOLE_SIZE);
        // SAFETY: the memory is mapped (host-visible) and owned by this set.
        unsafe { self.device.flush_mapped_memory_ranges(&[range]) }
            .call("vkFlushMappedMemoryRanges")
    }

    /// Copies `bytes` into a host-visible buffer at `offset`.
    pub fn write(&self, buffer: &Buffer, offset: u64, bytes: &[u8]) -> Result<(), GpuError> {
        // SAFETY: callers write only buffers whose last use has completed
        // (a slot's buffers after its fence, fresh buffers before any use).
        let mapped = unsafe { self.mapped_mut(buffer) }
            .ok_or_else(|| GpuError::Unsupported("write to a buffer the host cannot map".into()))?;
        let start = offset as usize;
        mapped[start..start + bytes.len()].copy_from_slice(bytes);
        self.flush(buffer)
    }

    /// Reads the first `len` bytes of a host-visible buffer, invalidating
    /// the mapped range first when the memory is not coherent.
    pub fn read(&self, buffer: &Buffer, len: usize) -> Result<Vec<u8>, GpuError> {
        if !buffer.coherent {
            let range = vk::MappedMemoryRange::default()
                .memory(buffer.memory)
                .offset(0)
                .size(vk::WHOLE_SIZE);
            // SAFETY: the memory is mapped and owned by this set.
            unsafe { self.device.invalidate_mapped_memory_ranges(&[range]) }
                .call("vkInvalidateMappedMemoryRanges")?;
        }
        // SAFETY: the GPU work that wrote the buffer has completed (the
        // caller waited on its fence) and nothing else holds a slice of it.
        let mapped = unsafe { self.mapped_mut(buffer) }
            .ok_or_else(|| GpuError::Unsupported("read of a buffer the host cannot map".into()))?;
        Ok(mapped[..len].to_vec())
    }

    /// A 2D device-local image with one view.
    pub fn image(
        &mut self,
        extent: vk::Extent2D,
        format: vk::Format,
        samples: vk::SampleCountFlags,
        usage: vk::ImageUsageFlags,
        aspect: vk::ImageAspectFlags,
        what: &'static str,
    ) -> Result<Image, GpuError> {
        self.image_with_levels(extent, format, samples, 1, usage, aspect, what)
    }

    /// A 2D device-local image of `levels` mip levels, with one view of
    /// them all.
    #[allow(clippy::too_many_arguments)]
    pub fn image_with_levels(
        &mut self,
        extent: vk::Extent2D,
        format: vk::Format,
        samples: vk::SampleCountFlags,
        levels: u32,
        usage: vk::ImageUsageFlags,
        aspect: vk::ImageAspectFlags,
        what: &'static str,
    ) -> Result<Image, GpuError> {
        let info = vk::ImageCreateInfo::default()
            .image_type(vk::ImageType::TYPE_2D)
            .format(format)
            .extent(vk::Extent3D {
                width: extent.width,
                height: extent.height,
                depth: 1,
            })
            .mip_levels(levels)
            .array_layers(1)
            .samples(samples)
            .tiling(vk::ImageTiling::OPTIMAL)
            .usage(usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE)
            .initial_layout(vk::ImageLayout::UNDEFINED);
        // SAFETY: a valid create-info (size and samples checked by the caller
        // against the device limits); recorded for destruction.
        let image = unsafe { self.device.create_image(&info, None) }.call("vkCreateImage")?;
        self.owned.push(Owned::Image(image));
        // SAFETY: `image` was just created on this device.
        let requirements = unsafe { self.device.get_image_memory_requirements(image) };
        let (memory, _) = self.allocate(
            requirements,
            vk::MemoryPropertyFlags::DEVICE_LOCAL,
            vk::MemoryPropertyFlags::empty(),
            what,
        )?;
        // SAFETY: fresh memory of an allowed type, bound once at offset 0.
        unsafe { self.device.bind_image_memory(image, memory, 0) }.call("vkBindImageMemory")?;
        let view_info = vk::ImageViewCreateInfo::default()
            .image(image)
            .view_type(vk::ImageViewType::TYPE_2D)
            .format(format)
            .subresource_range(vk::ImageSubresourceRange {
                level_count: levels,
                ..subresource_range(aspect)
            });
        // SAFETY: a view of every level of the image just created.
        let view =
            unsafe { self.device.create_image_view(&view_info, None) }.call("vkCreateImageView")?;
        self.owned.push(Owned::View(view));
        Ok(Image { image, view })
    }

    /// A sampler, destroyed with the set.
    pub fn sampler(&mut self, info: &vk::SamplerCreateInfo) -> Result<vk::Sampler, GpuError> {
        // SAFETY: a valid create-info; recorded for destruction.
        let sampler = unsafe { self.device.create_sampler(info, None) }.call("vkCreateSampler")?;
        self.owned.push(Owned::Sampler(sampler));
        Ok(sampler)
    }

    /// A descriptor pool, destroyed (with its sets) with the frame.
    pub fn descriptor_pool(
        &mut self,
        info: &vk::DescriptorPoolCreateInfo,
    ) -> Result<vk::DescriptorPool, GpuError> {
        // SAFETY: a valid create-info; recorded for destruction.
        let pool = unsafe { self.device.create_descriptor_pool(info, None) }
            .call("vkCreateDescriptorPool")?;
        self.owned.push(Owned::DescriptorPool(pool));
        Ok(pool)
    }
}

/// The whole of a one-level, one-layer image.
pub(crate) fn subresource_range(aspect: vk::ImageAspectFlags) -> vk::ImageSubresourceRange {
    vk::ImageSubresourceRange {
        aspect_mask: aspect,
        base_mip_level: 0,
        level_count: 1,
        base_array_layer: 0,
        layer_count: 1,
    }
}

impl Drop for ResourceSet {
    fn drop(&mut self) {
        let device = &self.device;
        // SAFETY: every handle was created on this device by this struct and
        // is destroyed once: objects newest first (views before their
        // images), then the memory they were bound to. Waiting for the
        // set's fence first guarantees the submission that last used them
        // has completed, even when an error cut a render short (other users
        // are the owner's to finish, see the struct's docs). A failed or
        // timed-out wait means a lost device, where freeing is all that is left.
        unsafe {
            let _ = device.wait_for_fences(&[self.fence], true, FENCE_TIMEOUT_NS);
            let mut memories = Vec::new();
            for owned in self.owned.drain(..).rev() {
                match owned {
                    Owned::Buffer(b) => device.destroy_buffer(b, None),
                    Owned::Image(i) => device.destroy_image(i, None),
                    Owned::View(v) => device.destroy_image_view(v, None),
                    Owned::Memory(m) => memories.push(m),
                    Owned::DescriptorPool(p) => device.destroy_descriptor_pool(p, None),
                    Owned::Sampler(s) => device.destroy_sampler(s, None),
                }
            }
            for memory in memories {
                device.free_memory(memory, None);
            }
        }
    }
}
