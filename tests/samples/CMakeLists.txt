# samples/embed, built and run the way a host uses persona: against the installed package
# (cmake --install into a scratch prefix, find_package and pkg-config), on lavapipe with validation.
if(NOT PERSONA_SANITIZE_ONLY AND TARGET persona_c)
  add_test(NAME embed_install
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/embed_install_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(embed_install PROPERTIES LABELS vulkan
    ENVIRONMENT "VK_ICD_FILENAMES=/usr/share/vulkan/icd.d/lvp_icd.x86_64.json" TIMEOUT 900)
endif()
