# Standalone driver: make -C pipelines/cgal [cgal|cgal-fixtures|cgal-clean]
.DEFAULT_GOAL := cgal
include cgal.mk
