# vsl_service: the batch service: http/ (the REST API and its server), queue/ (the SQLite queue,
# worker processes, campaigns) and slurm/ (the Slurm executor and its job folders).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

file(GLOB VSL_SERVICE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/http/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/queue/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/slurm/*.cpp)
add_library(vsl_service STATIC ${VSL_SERVICE_SOURCES})
target_include_directories(vsl_service PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vsl_service PUBLIC vsl_analysis vsl_jobs vsl_db nlohmann_json::nlohmann_json
                                         spdlog::spdlog Threads::Threads
                                  PRIVATE PkgConfig::HTTPLIB)
# The tests start real servers whose workers are `vsl worker` processes: tell them where vsl is,
# and which httplib to use as a client.
target_compile_definitions(vsl_service INTERFACE VSL_BINARY_DIR="${PROJECT_BINARY_DIR}"
                                                 VSL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_library(vsl_httplib INTERFACE)
target_link_libraries(vsl_httplib INTERFACE PkgConfig::HTTPLIB)
target_link_libraries(vsl_service INTERFACE vsl_httplib)

