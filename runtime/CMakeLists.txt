# The embeddable runtime, where the tracker and the engine meet: a worker thread tracks, the render
# thread draws the newest face state.
#   persona_runtime  the C++ API (runtime.h), a static library for the build tree's own programs
#   persona_c        libpersona.so: the C API (persona.h) and nothing else exported; what hosts link,
#                    installed with a CMake package and a pkg-config file (cmake/persona*.in)
add_library(persona_runtime STATIC src/runtime.cpp src/data_files.cpp)
add_library(persona::runtime ALIAS persona_runtime)
target_include_directories(persona_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(persona_runtime
  PUBLIC persona::core persona::engine persona::speech persona::video
  PRIVATE persona::animation persona::face persona::reference_head Threads::Threads ${CMAKE_DL_LIBS})
include(GNUInstallDirs)
# An installed library finds its data from where it lies: this path leads from the library's folder to it.
file(RELATIVE_PATH PERSONA_DATA_FROM_LIBDIR "${CMAKE_INSTALL_FULL_LIBDIR}" "${CMAKE_INSTALL_FULL_DATADIR}/persona")
target_compile_definitions(persona_runtime PRIVATE
  PERSONA_DATA_FROM_LIBDIR="${PERSONA_DATA_FROM_LIBDIR}"
  PERSONA_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets"
  PERSONA_ASSETS_BUILD_DIR="${PROJECT_BINARY_DIR}/assets")
persona_target_defaults(persona_runtime)

add_library(persona_c SHARED src/c_api.cpp)
add_library(persona::persona ALIAS persona_c)
# The command-line tool holds the name `persona`; the library is libpersona.so, persona::persona when installed.
set_target_properties(persona_c PROPERTIES OUTPUT_NAME persona EXPORT_NAME persona
  C_VISIBILITY_PRESET hidden CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(persona_c PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(persona_c PUBLIC Vulkan::Headers PRIVATE persona::runtime glm::glm)
# The static libraries inside stay inside: only persona.h's functions are exported.
target_link_options(persona_c PRIVATE "LINKER:--exclude-libs,ALL" "LINKER:--no-undefined")
persona_target_defaults(persona_c)

include(PersonaInstall)
