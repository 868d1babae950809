# The kcgmm command line: thin, argument parsing and calls into the library.
# Every cmd_<name>.cpp registers one subcommand (see commands.hpp).
file(GLOB KCGMM_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(kcgmm-cli main.cpp ${KCGMM_COMMAND_SOURCES})
set_target_properties(kcgmm-cli PROPERTIES OUTPUT_NAME kcgmm)
target_link_libraries(kcgmm-cli PRIVATE kcgmm CLI11::CLI11 nlohmann_json::nlohmann_json)
target_include_directories(kcgmm-cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
install(TARGETS kcgmm-cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The one-command body pipeline, end to end through the CLI (tests/pipeline).
if(KCGMM_BUILD_TESTS)
  add_test(NAME pipeline_cli_test
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/pipeline/pipeline_cli_test.sh $<TARGET_FILE:kcgmm-cli>
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  # Frame by frame in memory against --staged: identical poses; --stream, --timing.
  add_test(NAME live_pipeline_test
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/pipeline/live_pipeline_test.sh $<TARGET_FILE:kcgmm-cli>
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  # Video in (H.264 clips of the synthetic rig), bad videos, overlays with IoU.
  add_test(NAME video_pipeline_test
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/pipeline/video_pipeline_test.sh $<TARGET_FILE:kcgmm-cli>
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endif()

# kcgmm batch: killed and resumed, merged, failures recorded, bad manifests
# refused (tests/batch); sharded through GNU parallel when it is installed;
# long sequences in chunks.
if(KCGMM_BUILD_TESTS)
  add_test(NAME batch_cli_test
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/batch/batch_cli_test.sh $<TARGET_FILE:kcgmm-cli>
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  add_test(NAME batch_parallel_test
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/batch/batch_parallel_test.sh $<TARGET_FILE:kcgmm-cli>
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(batch_parallel_test PROPERTIES SKIP_RETURN_CODE 77)
  # --chunk: one sequence split across two shards and --jobs 2, stitched.
  add_test(NAME batch_chunk_test
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/batch/batch_chunk_test.sh $<TARGET_FILE:kcgmm-cli>
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endif()

# Issue 12's failing inputs, re-tried through the CLI (tests/cli).
if(KCGMM_BUILD_TESTS)
  add_test(NAME hardening_cli_test
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/cli/hardening_cli_test.sh $<TARGET_FILE:kcgmm-cli>
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endif()

# Segment widths from the hull: on by default, more accurate, resumable (tests/cli).
if(KCGMM_BUILD_TESTS)
  add_test(NAME widths_cli_test
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/cli/widths_cli_test.sh $<TARGET_FILE:kcgmm-cli>
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endif()

# One flag vocabulary (docs/cli.md): the shared options, lower-case help, the old
# spellings hidden, working and warning once (tests/cli/vocabulary_test.py).
if(KCGMM_BUILD_TESTS)
  add_test(NAME cli_vocabulary_test
           COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/cli/vocabulary_test.py $<TARGET_FILE:kcgmm-cli>
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endif()
