# vsl_db: the SQLite store (no physics: it stores and fetches).
file(GLOB VSL_DB_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(vsl_db STATIC ${VSL_DB_SOURCES})
target_include_directories(vsl_db PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vsl_db PUBLIC SQLite::SQLite3 Threads::Threads
                             PRIVATE nlohmann_json::nlohmann_json spdlog::spdlog)
