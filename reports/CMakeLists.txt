# Tables and figures (gnuplot, run as a program) from the results database. Depends only on the store.
add_library(flowarrest_reports
  bundle.cc
  critical_table.cc
  estimates_table.cc
  html_page.cc
  hysteresis_table.cc
  path_fabric.cc
  path_transient.cc
  figures.cc
  finite_size_table.cc
  flow_scaling.cc
  gnuplot.cc
  reference_comparison.cc
  reference_values.cc
  table_text.cc
  internal/arrest_time_figure.cc
  internal/contact_figures.cc
  internal/critical_values_figure.cc
  internal/figure_support.cc
  internal/measured.cc
  internal/phase_figures.cc
  internal/rheology_figure.cc
  internal/scaling_panel.cc
  internal/timeseries_figure.cc
)
target_link_libraries(flowarrest_reports PUBLIC flowarrest_db flowarrest_analysis PRIVATE flowarrest_fmt nlohmann_json::nlohmann_json
                      ${FLOWARREST_CMARK_GFM_EXTENSIONS_LIBRARY} ${FLOWARREST_CMARK_GFM_LIBRARY})
target_include_directories(flowarrest_reports PRIVATE ${FLOWARREST_CMARK_GFM_INCLUDE_DIR})
