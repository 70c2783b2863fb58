# The golden fixtures are computed by PyTorch (tools/make_golden.py) before
# the golden tests run.
find_program(DOME_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
add_test(NAME golden_fixtures
         COMMAND ${DOME_SYSTEM_PYTHON} ${CMAKE_SOURCE_DIR}/tools/make_golden.py --out ${DOME_TEST_DATA_DIR}/golden)
set_tests_properties(golden_fixtures PROPERTIES FIXTURES_SETUP golden TIMEOUT 600)
set(DOME_AREA_TEST_PROPERTIES FIXTURES_REQUIRED golden)

# A small end-to-end training run (tools/training/selftest.py); its exported
# weights and PyTorch outputs are checked in Dome by TrainedExport.
add_test(NAME training_selftest
         COMMAND ${DOME_SYSTEM_PYTHON} ${CMAKE_SOURCE_DIR}/tools/training/selftest.py ${DOME_TEST_DATA_DIR}/training)
set_tests_properties(training_selftest PROPERTIES FIXTURES_SETUP golden TIMEOUT 900)
