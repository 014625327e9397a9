# vsl_regress: the regression tool (`vsl regress`): loads a suite (suite/ holds the project's),
# runs each scene's job in this process and compares it with its baseline.
file(GLOB VSL_REGRESS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(vsl_regress STATIC ${VSL_REGRESS_SOURCES})
target_include_directories(vsl_regress PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vsl_regress PUBLIC vsl_analysis vsl_jobs nlohmann_json::nlohmann_json)
