# docs/config_reference.md against the loaders (every shipped problem file and config, and the
# `--example-config` of every command, compiled in from src/cli/example_configs.cc).
frlq_add_test(docs_config_reference_test
              SOURCES config_reference_test.cc ${PROJECT_SOURCE_DIR}/src/cli/example_configs.cc
              LINKS frlq::model frlq::tune frlq::identify frlq::pipeline frlq::batch frlq::frf)
target_include_directories(docs_config_reference_test PRIVATE ${PROJECT_SOURCE_DIR}/src)
