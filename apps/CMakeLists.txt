# The `vsl` binary: apps/vsl/ holds its command line, one file per command group, and the
# service's wiring; the work is done by the libraries below it.
file(GLOB VSL_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/vsl/*.cpp)
add_executable(vsl ${VSL_APP_SOURCES})
target_link_libraries(vsl PRIVATE vsl_service vsl_regress vsl_analysis vsl_jobs vsl_db vsl_engine
                                  vsl_httplib spdlog::spdlog)
set_target_properties(vsl PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
