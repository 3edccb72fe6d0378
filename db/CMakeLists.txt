# The campaign results store. Knows nothing of the engine.
add_library(flowarrest_db
  internal/connection.cc
  internal/critical_value_rows.cc
  internal/dump_format.cc
  internal/dumped_tables.cc
  internal/migrations.cc
  internal/new_database_file.cc
  internal/result_rows.cc
  internal/run_rows.cc
  internal/schema.cc
  internal/sql_literal.cc
  internal/state_point_aggregate.cc
  internal/store_error.cc
  internal/text_query.cc
  dump.cc
  records.cc
  store.cc
)
target_include_directories(flowarrest_db PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flowarrest_db PRIVATE SQLiteCpp SQLite::SQLite3)
