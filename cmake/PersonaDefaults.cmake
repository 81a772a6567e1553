# Compiler settings every persona target shares: warnings (errors in CI) and optional sanitizers.

set(PERSONA_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast
    -Wcast-align -Woverloaded-virtual -Wnull-dereference -Wimplicit-fallthrough)
if(PERSONA_WERROR)
  list(APPEND PERSONA_WARNINGS -Werror)
  # GCC 12 at -O3 (Release) reports overlapping copies and null dereferences inside libstdc++'s
  # std::string and std::vector after inlining (GCC bug 105329 and its kin): false positives that
  # would fail Release builds, so they stay warnings there.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    list(APPEND PERSONA_WARNINGS -Wno-error=restrict -Wno-error=null-dereference)
  endif()
endif()

if(PERSONA_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# persona_target_defaults(<target>): apply the project's warning flags to a target of ours.
function(persona_target_defaults target)
  target_compile_options(${target} PRIVATE $<$<COMPILE_LANGUAGE:CXX>:${PERSONA_WARNINGS}>)
endfunction()
