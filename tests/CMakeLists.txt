find_package(GTest REQUIRED)
include(GoogleTest)

add_library(hdm_test_support STATIC support/test_support.cpp support/allocation_counter.cpp support/process.cpp)
target_include_directories(hdm_test_support PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
# Some tests check against ODE itself (its mass functions), so they see its headers as the library does.
target_link_libraries(hdm_test_support PUBLIC hdm::hdm GTest::gtest PkgConfig::ODE)
target_compile_definitions(hdm_test_support PUBLIC dDOUBLE)
target_compile_definitions(hdm_test_support PRIVATE HDM_DEFAULT_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data"
                                                    HDM_EXECUTABLE="$<TARGET_FILE:hdm_cli>"
                                                    HDM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(hdm_test_support hdm_cli)

# One test executable per folder keeps link times down; one test file per source file.
file(GLOB HDM_TEST_DIRS LIST_DIRECTORIES true RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}" "${CMAKE_CURRENT_SOURCE_DIR}/*")
foreach(dir IN LISTS HDM_TEST_DIRS)
  if(IS_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}/${dir}" AND NOT dir STREQUAL "support")
    file(GLOB sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*_test.cpp")
    if(sources)
      hdm_add_test(hdm_${dir}_tests ${sources})
    endif()
  endif()
endforeach()

# MuJoCo checks the exported MJCF model (tests/model/mjcf_export_test.cpp) independently of ODE. It
# is required: scripts/install-deps.sh installs libmujoco-dev, and a machine without it fails here
# rather than skipping the check.
# Found by header and library rather than Debian's mujocoConfig.cmake, which names qhull's include folder
# (a package the check does not need).
find_path(HDM_MUJOCO_INCLUDE_DIR mujoco/mujoco.h REQUIRED)
find_library(HDM_MUJOCO_LIBRARY mujoco REQUIRED)
target_include_directories(hdm_model_tests SYSTEM PRIVATE "${HDM_MUJOCO_INCLUDE_DIR}")
target_link_libraries(hdm_model_tests PRIVATE "${HDM_MUJOCO_LIBRARY}")

# hdm view (docs/view.md): the API tests speak to the server with cpp-httplib's client; the end-to-end
# test drives Debian's chromium with Playwright (web/node_modules/playwright-core) on CMU 02_01 and keeps
# its screenshots in tests/view-screenshots/ of the build tree. A missing chromium or node fails it.
target_link_libraries(hdm_view_tests PRIVATE PkgConfig::HTTPLIB)
find_program(HDM_NODE node REQUIRED)
add_test(NAME view.e2e
         COMMAND "${HDM_NODE}" "${CMAKE_CURRENT_SOURCE_DIR}/view/view_e2e.cjs" "$<TARGET_FILE:hdm_cli>"
                 "${PROJECT_SOURCE_DIR}/../shared/data/cmu-02_01-walk/examples/cooper-motion.c3d"
                 "${CMAKE_CURRENT_BINARY_DIR}/view-e2e" "${PROJECT_SOURCE_DIR}/web")
set_tests_properties(view.e2e PROPERTIES LABELS browser SKIP_RETURN_CODE 77 TIMEOUT 600)

# The installed package: consumer/run.cmake installs this build into a fresh prefix, then builds and runs
# the project in consumer/ against it. A sanitized libhdm.a needs the sanitizer runtimes at the link.
set(HDM_CONSUMER_LINKER_FLAGS "")
if(HDM_SANITIZE)
  set(HDM_CONSUMER_LINKER_FLAGS "-fsanitize=address,undefined")
endif()
add_test(NAME hdm_install_consumer
         COMMAND "${CMAKE_COMMAND}" "-DHDM_BUILD_DIR=${PROJECT_BINARY_DIR}" "-DHDM_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
                 "-DHDM_WORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer" "-DHDM_VERSION=${PROJECT_VERSION}"
                 "-DHDM_INSTALL_LIBDIR=${CMAKE_INSTALL_LIBDIR}" "-DHDM_GENERATOR=${CMAKE_GENERATOR}"
                 "-DHDM_CXX_COMPILER=${CMAKE_CXX_COMPILER}" "-DHDM_BUILD_TYPE=${CMAKE_BUILD_TYPE}"
                 "-DHDM_CXX_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}"
                 "-DHDM_EXE_LINKER_FLAGS=${HDM_CONSUMER_LINKER_FLAGS}"
                 -P "${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake")
set_tests_properties(hdm_install_consumer PROPERTIES LABELS install)

# The Python module's pytest suite (tests/python, docs/python.md): one CTest test per file, so that they
# run in parallel with the rest; they import the package from the build tree.
if(HDM_BUILD_PYTHON)
  file(GLOB HDM_PYTEST_FILES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py")
  foreach(file IN LISTS HDM_PYTEST_FILES)
    get_filename_component(name "${file}" NAME_WE)
    add_test(NAME python.${name} COMMAND "${HDM_PYTHON_EXECUTABLE}" -m pytest -q -p no:cacheprovider "${file}"
             WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
    set_tests_properties(python.${name} PROPERTIES LABELS python
      ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;MPLBACKEND=Agg;HDM_EXECUTABLE=$<TARGET_FILE:hdm_cli>;HDM_SOURCE_DIR=${PROJECT_SOURCE_DIR};HDM_DEFAULT_SHARED_DATA=${PROJECT_SOURCE_DIR}/../shared/data")
  endforeach()
endif()

# The stream's tests speak ZeroMQ themselves (a publisher in the test).
target_link_libraries(hdm_stream_tests PRIVATE "${HDM_ZMQ_LIBRARY}")

# hdm batch against the real services (docs/batch.md): a PostgreSQL server and a single-node Slurm
# cluster, each started by a CTest fixture (tests/batch_services.sh over scripts/services/) and
# stopped after the tests. A service that fails to start fails the tests that need it; none skips.
# tests/batch/services_test.py builds the trial set (the shared data, synthetic walks with noise, two
# corrupt files) and checks the catalog against single hdm analyze runs.
find_program(HDM_PYTHON3 python3 REQUIRED)
foreach(service postgres slurm)
  add_test(NAME batch.service.${service}.start
           COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/batch_services.sh" start ${service} "${PROJECT_BINARY_DIR}")
  add_test(NAME batch.service.${service}.stop
           COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/batch_services.sh" stop ${service} "${PROJECT_BINARY_DIR}")
  set_tests_properties(batch.service.${service}.start PROPERTIES FIXTURES_SETUP ${service} LABELS services TIMEOUT 180)
  set_tests_properties(batch.service.${service}.stop PROPERTIES FIXTURES_CLEANUP ${service} LABELS services)
endforeach()
set(HDM_BATCH_TEST_ENV "HDM_EXECUTABLE=$<TARGET_FILE:hdm_cli>;HDM_BUILD_DIR=${PROJECT_BINARY_DIR};HDM_SOURCE_DIR=${PROJECT_SOURCE_DIR};HDM_DEFAULT_SHARED_DATA=${PROJECT_SOURCE_DIR}/../shared/data")
add_test(NAME batch.postgres COMMAND "${HDM_PYTHON3}" "${CMAKE_CURRENT_SOURCE_DIR}/batch/services_test.py" postgres)
set_tests_properties(batch.postgres PROPERTIES FIXTURES_REQUIRED postgres LABELS "services;slow" TIMEOUT 900
                     ENVIRONMENT "${HDM_BATCH_TEST_ENV}")
add_test(NAME batch.slurm COMMAND "${HDM_PYTHON3}" "${CMAKE_CURRENT_SOURCE_DIR}/batch/services_test.py" slurm)
set_tests_properties(batch.slurm PROPERTIES FIXTURES_REQUIRED "postgres;slurm" LABELS "services;slow" TIMEOUT 1200
                     ENVIRONMENT "${HDM_BATCH_TEST_ENV}")
