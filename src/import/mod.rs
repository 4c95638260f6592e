//! Files a scene brings in: Wavefront OBJ meshes (`obj.rs`). Each is parsed into plain data
//! with its own diagnostics, located in its own file; the build step places it under the
//! transform and material current at its `obj` line.

pub mod obj;

pub use obj::ObjMesh;
