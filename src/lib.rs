//! vkshade: an offscreen Vulkan renderer of classic shading, as the course notes teach it.
pub mod bench;
pub mod gpu;
pub mod image;
pub mod mesh;
pub mod render;
pub mod scene;
pub mod shading;
pub mod study;
