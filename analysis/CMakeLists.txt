# vsl_analysis: curves against curves and references (comparison, the accuracy study's errors,
# reference CSV files) and their plots (SVG, text). Below the service: no HTTP, no queue.
file(GLOB VSL_ANALYSIS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(vsl_analysis STATIC ${VSL_ANALYSIS_SOURCES})
target_include_directories(vsl_analysis PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vsl_analysis PUBLIC vsl_jobs vsl_db nlohmann_json::nlohmann_json)
