# persona_asset: the avatar on the CPU — glTF loading and validation, the CPU reference morph + skin
# deformation, animation sampling, ARKit target-name binding and the glTF animation export. No Vulkan.
add_library(persona_asset STATIC
  avatar_asset.cpp
  mesh_normals.cpp
  gltf_validate.cpp
  gltf_accessors.cpp
  gltf_nodes.cpp
  gltf_mesh.cpp
  gltf_materials.cpp
  gltf_animation.cpp
  gltf_loader.cpp
  gltf_export.cpp
  retarget.cpp
  deform_cpu.cpp)
add_library(persona::asset ALIAS persona_asset)
target_include_directories(persona_asset PUBLIC ${PROJECT_SOURCE_DIR}/engine/include)
target_link_libraries(persona_asset PUBLIC persona::core glm::glm PRIVATE TinyGLTF::TinyGLTF PkgConfig::STB nlohmann_json::nlohmann_json)
persona_target_defaults(persona_asset)
