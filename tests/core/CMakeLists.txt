frlq_add_test(core_test SOURCES input_error_test.cc input_file_test.cc yaml_view_test.cc
                                result_directory_test.cc
              LINKS frlq::core)
