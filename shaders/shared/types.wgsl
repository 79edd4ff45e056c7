// The GPU-visible structs (GpuParams, GpuObject, ...) and the bindings of
// group 0 are generated from src/gpu/layout.rs (`gpu_structs!`, `Slot`),
// ahead of this file. The render settings are copied from their storage
// buffer `params_in` into this private copy once per invocation (see
// `Slot::Params`).
var<private> params: GpuParams;
