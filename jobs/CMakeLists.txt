# The runner, generation and element tests, and one file per loading path under paths/.
file(GLOB VSL_JOBS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/paths/*.cpp)
add_library(vsl_jobs STATIC ${VSL_JOBS_SOURCES})
target_include_directories(vsl_jobs PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vsl_jobs PUBLIC vsl_engine nlohmann_json::nlohmann_json PRIVATE NLopt::nlopt_cxx)
target_compile_options(vsl_jobs PRIVATE -O2)
