# Tables and figures (gnuplot, run as a program) from the results database. Depends only on the store.
add_library(flowarrest_reports
  critical_table.cc
  figures.cc
  gnuplot.cc
)
target_link_libraries(flowarrest_reports PUBLIC flowarrest_db PRIVATE fmt::fmt)
