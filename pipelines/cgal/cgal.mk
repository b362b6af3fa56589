# Rules for the CGAL Mesh_3 pipeline (tetbound). Meant to be included, e.g.
#   include pipelines/cgal/cgal.mk
# from a Makefile in any directory; all paths are derived from this file's
# location. Standalone use: make -C pipelines/cgal
#
# CGAL 5.5 is header-only; it needs Boost headers, GMP and MPFR (for the
# exact predicates of Epick). Debian 12: apt-get install libcgal-dev.

CGAL_DIR      := $(patsubst %/,%,$(dir $(lastword $(MAKEFILE_LIST))))
CGAL_BUILD    := $(CGAL_DIR)/build
CGAL_MESH3    := $(CGAL_BUILD)/mesh3
CGAL_FIXTURES := $(CGAL_DIR)/../../tests/data/cgal

CGAL_CXX      ?= g++
CGAL_CXXFLAGS ?= -std=c++17 -O2 -DNDEBUG -Wall -Wextra -Wno-unused-parameter
CGAL_LDLIBS   ?= -lgmp -lmpfr

.PHONY: cgal cgal-fixtures cgal-clean

cgal: $(CGAL_MESH3)

$(CGAL_MESH3): $(CGAL_DIR)/mesh3.cpp $(lastword $(MAKEFILE_LIST))
	@mkdir -p $(CGAL_BUILD)
	$(CGAL_CXX) $(CGAL_CXXFLAGS) -o $@ $< $(CGAL_LDLIBS)

# Regenerate the committed test fixtures (see tests/data/cgal/README.md).
# CGAL_DATA: extracted data/meshes/ of /usr/share/doc/libcgal-dev/data.tar.gz
CGAL_DATA       ?= /tmp/cgaldata/data/meshes
CGAL_HAND_ARGS  ?= --odt --facet-size 0.04 --cell-size 0.04 --seed 0
CGAL_FEMUR_ARGS ?= --facet-size 0.025 --cell-size 0.025 --facet-distance 0.003 --seed 0
cgal-fixtures: $(CGAL_MESH3)
	@test -d $(CGAL_DATA) || { echo "CGAL_DATA=$(CGAL_DATA) missing; extract /usr/share/doc/libcgal-dev/data.tar.gz"; exit 1; }
	$(CGAL_MESH3) $(CGAL_DATA)/hand.off $(CGAL_FIXTURES)/hand-odt.mesh $(CGAL_HAND_ARGS)
	$(CGAL_MESH3) $(CGAL_DATA)/femur.off $(CGAL_FIXTURES)/femur-default.mesh $(CGAL_FEMUR_ARGS)
	python3 $(CGAL_DIR)/check_medit.py $(CGAL_FIXTURES)/hand-odt.mesh $(CGAL_FIXTURES)/femur-default.mesh

cgal-clean:
	rm -rf $(CGAL_BUILD)
