# The hdm library: every algorithm lives here; the CLI is a thin layer over it.
file(GLOB HDM_LIBRARY_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/hdm/*/*.cpp")
file(GLOB HDM_DATA_FILES CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/data/markersets/*.toml")

hdm_embed_files("${CMAKE_CURRENT_BINARY_DIR}/generated/embedded_data.cpp" ${HDM_DATA_FILES})
configure_file("${CMAKE_CURRENT_SOURCE_DIR}/hdm/core/version.h.in"
               "${CMAKE_CURRENT_BINARY_DIR}/generated/hdm/core/version.h" @ONLY)

add_library(hdm ${HDM_LIBRARY_SOURCES} "${CMAKE_CURRENT_BINARY_DIR}/generated/embedded_data.cpp")
add_library(hdm::hdm ALIAS hdm)
target_include_directories(hdm PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}"
                                      "${CMAKE_CURRENT_BINARY_DIR}/generated")
target_link_libraries(hdm PUBLIC PkgConfig::ODE Eigen3::Eigen nlohmann_json::nlohmann_json fmt::fmt
                                 Threads::Threads
                          PRIVATE tomlplusplus::tomlplusplus)
target_compile_definitions(hdm PUBLIC dDOUBLE)
hdm_set_warnings(hdm)

add_executable(hdm_cli cli/main.cpp)
file(GLOB HDM_CLI_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp")
list(REMOVE_ITEM HDM_CLI_SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/cli/main.cpp")
target_sources(hdm_cli PRIVATE ${HDM_CLI_SOURCES})
set_target_properties(hdm_cli PROPERTIES OUTPUT_NAME hdm RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}")
target_link_libraries(hdm_cli PRIVATE hdm::hdm CLI11::CLI11)
hdm_set_warnings(hdm_cli)
