# GLSL sources; compiled to SPIR-V with glslang at build time and embedded (cmake/PersonaShaders.cmake).
# persona_shaders is an INTERFACE target carrying the generated headers.
file(GLOB _shader_sources CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/*.vert ${CMAKE_CURRENT_SOURCE_DIR}/*.frag ${CMAKE_CURRENT_SOURCE_DIR}/*.comp)
persona_add_shaders(persona_shaders ${_shader_sources})
