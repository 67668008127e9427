# The node editor's engine side (issue 31): the session that applies edits, keeps undo and
# redo, and renders on its own thread; apps/editor keeps only the HTTP server and the page.
add_library(strata_session STATIC session.cpp)
target_include_directories(strata_session PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/modules>)
target_link_libraries(strata_session PUBLIC strata_hybrid PRIVATE $<BUILD_INTERFACE:strata_warnings>)
