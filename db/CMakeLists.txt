# db: SQLite schema, migrations, repositories, job queue (a later issue). Interface target for
# now, carrying its dependency, so the layering of DESIGN.md is in place.
add_library(wetbase_db INTERFACE)
target_link_libraries(wetbase_db INTERFACE SQLite::SQLite3)
