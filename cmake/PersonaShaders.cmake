# persona_add_shaders(<target> <shader>...): compile GLSL from shaders/ to SPIR-V with glslang at build
# time and embed it. Each shader 'name.stage' becomes a generated header '<target>/name_stage.spv.h'
# holding 'static const uint32_t name_stage_spv[]'. <target> is an INTERFACE library carrying the headers.
function(persona_add_shaders target)
  set(out_dir "${CMAKE_CURRENT_BINARY_DIR}/generated")
  set(headers)
  foreach(shader IN LISTS ARGN)
    get_filename_component(src "${shader}" ABSOLUTE)
    get_filename_component(file "${shader}" NAME)
    string(REPLACE "." "_" var "${file}")
    set(header "${out_dir}/${target}/${var}.spv.h")
    add_custom_command(
      OUTPUT "${header}"
      COMMAND ${CMAKE_COMMAND} -E make_directory "${out_dir}/${target}"
      COMMAND ${GLSLANG_VALIDATOR} -V --target-env vulkan1.2 --vn ${var}_spv -o "${header}" "${src}"
      DEPENDS "${src}"
      COMMENT "glslang: ${file} -> SPIR-V"
      VERBATIM)
    list(APPEND headers "${header}")
  endforeach()
  add_custom_target(${target}_compile DEPENDS ${headers})
  add_library(${target} INTERFACE)
  add_dependencies(${target} ${target}_compile)
  target_include_directories(${target} INTERFACE "${out_dir}")
endfunction()
