# A host of persona, built against the installed package (not part of persona's own build):
#   cmake --install <persona-build> --prefix <P>
#   cmake -S samples/embed -B <B> -DCMAKE_PREFIX_PATH=<P> && cmake --build <B>
cmake_minimum_required(VERSION 3.25)
project(persona_embed C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)

find_package(persona 0.1 CONFIG REQUIRED)  # persona::persona: libpersona.so and persona/persona.h
find_package(Vulkan REQUIRED)              # the host creates its own instance and device
find_package(Threads REQUIRED)             # the audio thread
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)  # stb_image_write for the PNGs

add_executable(embed embed.c)
target_link_libraries(embed PRIVATE persona::persona Vulkan::Vulkan Threads::Threads PkgConfig::STB m)
if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(embed PRIVATE -Wall -Wextra -Wpedantic)
endif()
