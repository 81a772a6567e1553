# Dear ImGui's GLFW and Vulkan backends ship as sources in libimgui-dev; compiled here, with Vulkan
# entry points loaded at run time (the viewer uses volk, the backend its own loader callback).
set(_imgui_backends /usr/share/doc/libimgui-dev/examples/backends)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
add_library(persona_imgui_backends STATIC ${_imgui_backends}/imgui_impl_glfw.cpp ${_imgui_backends}/imgui_impl_vulkan.cpp)
target_include_directories(persona_imgui_backends SYSTEM PUBLIC /usr/include/imgui/backends)
target_compile_definitions(persona_imgui_backends PUBLIC IMGUI_IMPL_VULKAN_NO_PROTOTYPES VK_NO_PROTOTYPES)
target_link_libraries(persona_imgui_backends PUBLIC PkgConfig::IMGUI PkgConfig::GLFW Vulkan::Headers)

pkg_check_modules(PORTAUDIO REQUIRED IMPORTED_TARGET portaudio-2.0)
add_executable(persona_viewer viewer.cpp vulkan_window.cpp sound.cpp)
target_link_libraries(persona_viewer PRIVATE persona::runtime persona::synth persona::volk persona_imgui_backends
                      PkgConfig::GLFW PkgConfig::PORTAUDIO CLI11::CLI11)
persona_target_defaults(persona_viewer)
target_compile_options(persona_viewer PRIVATE -Wno-missing-field-initializers)  # Vulkan structs: {sType} and the rest zero
