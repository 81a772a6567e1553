# Generated and bundled data: the reference head and its face model, the phone-to-unit matrix M,
# the demo line. Each sub-folder owns its generator or data.
file(GLOB _asset_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir IN LISTS _asset_dirs)
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
