# db: SQLite schema, migrations, repositories (sweeps, runs, results, histories, fits) and the
# job queue. The only folder with SQL; depends on nothing of ours (DESIGN.md).
add_library(wetbase_db
  error.cpp
  sqlite.cpp
  schema.cpp
  store.cpp
  sweeps.cpp
  queue.cpp
  fits.cpp
  locks.cpp
  import.cpp
)
target_include_directories(wetbase_db PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(wetbase_db PUBLIC SQLite::SQLite3 PRIVATE nlohmann_json::nlohmann_json
                      wetbase_warnings)
