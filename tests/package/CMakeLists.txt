# Installs the build into a temporary prefix and builds outside consumers of each component.
add_test(NAME package_consumers
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package_test.sh ${PROJECT_BINARY_DIR}
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(package_consumers PROPERTIES TIMEOUT 600 LABELS "package")
