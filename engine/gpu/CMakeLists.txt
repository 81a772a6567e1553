# persona_engine: the Vulkan engine (README.md in this folder walks through it).
add_library(persona_engine
  allocator.cpp
  camera.cpp
  commands.cpp
  context.cpp
  deform_pass.cpp
  engine.cpp
  gpu_avatar.cpp
  offscreen.cpp
  png.cpp
  raster_pass.cpp
  resources.cpp
  upload.cpp)
add_library(persona::engine ALIAS persona_engine)
target_include_directories(persona_engine PUBLIC ${PROJECT_SOURCE_DIR}/engine/include PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(persona_engine
  PUBLIC persona::asset persona::core persona::volk glm::glm
  PRIVATE persona_shaders PkgConfig::STB)
persona_target_defaults(persona_engine)
# Vulkan structs are initialised as `VkFooInfo info{VK_STRUCTURE_TYPE_FOO}` (the rest zeroed on purpose).
target_compile_options(persona_engine PRIVATE -Wno-missing-field-initializers)
