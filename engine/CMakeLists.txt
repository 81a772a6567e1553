# engine/asset: the avatar on the CPU (glTF loading and validation, CPU reference morph + skin,
#               target-name matching). No Vulkan.
# engine/gpu:   the Vulkan engine (context, memory, the deformation compute pass, raster, readback).
add_subdirectory(asset)
add_subdirectory(gpu)
