# tetbound pipelines: real surfaces -> TetGen / CGAL Mesh_3 -> tetbound improve -> Table 1.
#
#   make -C pipelines small            # CI: 2 surfaces, both generators (results/small/)
#   make -C pipelines -j2 table        # the corpus in SURFACES (results/full/)
#   make -C pipelines K=4 BOUNDARY=pin METHOD=qp FLAGS=--finish table
#
#   make -C pipelines -j2 table PEERS="tetgen-O tetgen-qO gmsh-opt gmsh-relocate gmsh-netgen"
#
# Variables: SURFACES, TG_VARIANTS, CGAL_VARIANTS, CGAL_SIZE, K, BOUNDARY, METHOD,
# FLAGS, TIMEOUT (seconds per tetbound run, 0 = none), B (work dir), RESULTS,
# PEERS (default empty): other optimisers run on the same meshes (peers.mk), one row
# each next to tetbound's, with keeps_connectivity measured. tetgen-O = `tetgen
# -rqS0O9/7` (flips + smoothing, no Steiner points; never keeps connectivity),
# tetgen-qO = `tetgen -rq1.2O9/7` (adds Steiner points), gmsh-opt / gmsh-relocate /
# gmsh-netgen = gmsh 4.8's optimize("" / "Relocate3D" / "Netgen", force=True) via
# libgmsh (default optimiser swaps; Relocate3D keeps connectivity; Netgen is not
# compiled into Debian's gmsh, so its rows are errors). `make peers` = peer rows only.
# Everything is read from Debian packages; nothing touches the network.
# Every output is written under a temporary name and renamed into place, and
# every target is a file, so `make -j N` is safe and reruns only what is stale
# (changing a generator's flags, K/BOUNDARY/METHOD/FLAGS or the tetbound
# binary reruns exactly the affected steps).

SHELL := /bin/bash
.DELETE_ON_ERROR:
.SUFFIXES:
.SECONDARY:
.DEFAULT_GOAL := help

# ---- what to run (edit freely) ------------------------------------------
SURFACES      ?= elephant hand femur fandisk knot1 homer triceratops cow eight
TG_VARIANTS   ?= pq12Y pq12 p
CGAL_VARIANTS ?= odt default
CGAL_SIZE     ?= 0.03
K             ?= 5
BOUNDARY      ?= free
METHOD        ?= fast
FLAGS         ?=
TIMEOUT       ?= 0
B             ?= build/full
RESULTS       ?= results/full

# generator variants: tg-<name> and cgal-<name>
TG_pq12Y      ?= -pq1.2Y
TG_pq12       ?= -pq1.2
TG_p          ?= -p
CGAL_odt      ?= --odt --facet-size $(CGAL_SIZE) --cell-size $(CGAL_SIZE) --seed 0
CGAL_default  ?= --facet-size $(CGAL_SIZE) --cell-size $(CGAL_SIZE) --seed 0
# ---------------------------------------------------------------------------

NICE      ?= nice -n 10
PY        ?= python3
DATA_TAR  ?= /usr/share/doc/libcgal-dev/data.tar.gz
TETBOUND  ?= $(abspath ../target/release/tetbound)
CGAL_CXX  ?= $(NICE) g++
include cgal/cgal.mk
MESH3     := $(CGAL_MESH3)

empty :=
space := $(empty) $(empty)
RUN    ?= K$(K)-$(BOUNDARY)-$(METHOD)$(subst $(space),,$(FLAGS))
RUNDIR := $(B)/run-$(RUN)

CASES := $(foreach s,$(SURFACES),$(foreach v,$(TG_VARIANTS),$(s)__tg-$(v)) \
                                 $(foreach v,$(CGAL_VARIANTS),$(s)__cgal-$(v)))
ROWS  := $(CASES:%=$(RUNDIR)/rows/%.csv)

mesh_of = $(B)/meshes/$(1).$(if $(findstring __tg-,$(1)),node,mesh)
gen_of  = $(if $(findstring __tg-,$(1)),tetgen,cgal-mesh3)

define need
command -v $(1) >/dev/null || { echo "error: '$(1)' not found. Install it: sudo apt-get install -y $(2)" >&2; exit 1; }
endef
include peers.mk

.PHONY: help small table surfaces meshes check-deps clean FORCE

help:
	@echo "targets: small (CI), table (SURFACES x generators -> $(RESULTS)/table1.{csv,md}),"
	@echo "         peers (PEERS=\"$(PEERS_ALL)\"), surfaces, meshes, check-deps, clean"
	@echo "SURFACES=$(SURFACES)"
	@echo "TG_VARIANTS=$(TG_VARIANTS) CGAL_VARIANTS=$(CGAL_VARIANTS) CGAL_SIZE=$(CGAL_SIZE)"
	@echo "K=$(K) BOUNDARY=$(BOUNDARY) METHOD=$(METHOD) FLAGS=$(FLAGS) TIMEOUT=$(TIMEOUT) B=$(B)"

# CI: two small surfaces, both generators, coarse sizes.
SMALL_ARGS ?= SURFACES="hand femur" TG_VARIANTS="pq12Y p" CGAL_VARIANTS="odt default" \
              CGAL_SIZE=0.05 B=build/small RESULTS=results/small TIMEOUT=300 \
              FLAGS="--max-iterations 1000"
small:
	$(MAKE) --no-print-directory $(SMALL_ARGS) table

check-deps:
	@$(call need,tetgen,tetgen)
	@$(call need,g++,g++)
	@$(call need,$(PY),python3)
	@test -f /usr/include/CGAL/version.h || { echo "error: CGAL headers missing. Install them: sudo apt-get install -y libcgal-dev" >&2; exit 1; }
	@test -f $(DATA_TAR) || { echo "error: $(DATA_TAR) missing. Install it: sudo apt-get install -y libcgal-demo" >&2; exit 1; }
	@test -x $(TETBOUND) || { echo "error: $(TETBOUND) missing. Build it: (cd .. && cargo build --release)" >&2; exit 1; }

$(DATA_TAR):
	@echo "error: $@ missing (the CGAL sample surfaces). Install it: sudo apt-get install -y libcgal-demo" >&2; exit 1
$(TETBOUND):
	@echo "error: $@ missing. Build it: (cd $(abspath ..) && cargo build --release)" >&2; exit 1
/usr/include/CGAL/version.h:
	@echo "error: CGAL headers missing. Install them: sudo apt-get install -y libcgal-dev" >&2; exit 1
$(MESH3): /usr/include/CGAL/version.h

# ---- flag files: rewritten only when their content changes ----------------
$(B)/flags/tg-%.flags: FORCE
	@mkdir -p $(@D); echo 'tetgen $(TG_$*) (tetgen 1.5.0 from Debian package tetgen)' > $@.tmp; \
	 cmp -s $@.tmp $@ && rm $@.tmp || mv $@.tmp $@
$(B)/flags/cgal-%.flags: FORCE
	@mkdir -p $(@D); echo 'mesh3 $(CGAL_$*) (pipelines/cgal/mesh3.cpp, CGAL 5.5.1)' > $@.tmp; \
	 cmp -s $@.tmp $@ && rm $@.tmp || mv $@.tmp $@
$(RUNDIR)/run.flags: FORCE
	@mkdir -p $(@D); echo 'improve -K $(K) --boundary $(BOUNDARY) --method $(METHOD) $(FLAGS)' > $@.tmp; \
	 cmp -s $@.tmp $@ && rm $@.tmp || mv $@.tmp $@

# ---- 1. surfaces: extract from libcgal-demo's archive, check closed+manifold
surfaces: $(SURFACES:%=$(B)/surfaces/%.ok)
$(B)/surfaces/%.off: $(DATA_TAR)
	@mkdir -p $(@D)
	tar -xzOf $(DATA_TAR) data/meshes/$*.off > $@.tmp || { rm -f $@.tmp; echo "error: data/meshes/$*.off is not in $(DATA_TAR) (edit SURFACES)" >&2; exit 1; }
	mv $@.tmp $@
$(B)/surfaces/%.ok: $(B)/surfaces/%.off tools/check_surface.py
	$(PY) tools/check_surface.py $< > $@.tmp
	mv $@.tmp $@

# ---- 2. generators. Target = MESH.cmd (the exact command line, written last);
# the mesh itself is MESH.node/.ele/.face (TetGen) or MESH.mesh (CGAL). A failed
# generator leaves a .cmd with a FAILED line, which becomes a table row.
meshes: $(CASES:%=$(B)/meshes/%.cmd)

define TG_RULE
$(B)/meshes/%__tg-$(1).cmd: $(B)/surfaces/%.ok $(B)/flags/tg-$(1).flags
	@$$(call need,tetgen,tetgen)
	@rm -rf $$@.d; mkdir -p $$@.d; cp $(B)/surfaces/$$*.off $$@.d/$$*.off
	@echo "tetgen $(TG_$(1)) $$*.off   [$$*.off = data/meshes/$$*.off of $(DATA_TAR)]" > $$@.d/cmd
	@echo "# tetgen 1.5.0 ($$$$(dpkg-query -W -f='$$$${Version}' tetgen 2>/dev/null)), $$$$(date -u +%FT%TZ), $$$$(uname -n)" >> $$@.d/cmd
	cd $$@.d && $(NICE) tetgen $(TG_$(1)) $$*.off > tetgen.log 2>&1; rc=$$$$?; \
	if [ $$$$rc -eq 0 ]; then \
	  mv $$*.1.ele $(abspath $(B))/meshes/$$*__tg-$(1).ele && mv $$*.1.face $(abspath $(B))/meshes/$$*__tg-$(1).face && \
	  mv $$*.1.node $(abspath $(B))/meshes/$$*__tg-$(1).node; \
	else echo "FAILED exit $$$$rc: $$$$(tail -n 3 tetgen.log | tr '\n' ' ')" >> cmd; echo "tetgen failed on $$*, see $$@.d" >&2; fi
	@mv $$@.d/tetgen.log $(B)/meshes/$$*__tg-$(1).log; mv $$@.d/cmd $$@; rm -rf $$@.d
endef
$(foreach v,$(TG_VARIANTS),$(eval $(call TG_RULE,$(v))))

define CGAL_RULE
$(B)/meshes/%__cgal-$(1).cmd: $(B)/surfaces/%.ok $(B)/flags/cgal-$(1).flags $(MESH3)
	@mkdir -p $$(@D)
	@echo "mesh3 $$*.off $$*__cgal-$(1).mesh $(CGAL_$(1))   [mesh3 = pipelines/cgal/build/mesh3; $$*.off = data/meshes/$$*.off of $(DATA_TAR)]" > $$@.tmp
	@echo "# CGAL $$$$(dpkg-query -W -f='$$$${Version}' libcgal-dev 2>/dev/null), $$$$(date -u +%FT%TZ), $$$$(uname -n)" >> $$@.tmp
	$(NICE) $(abspath $(MESH3)) $(B)/surfaces/$$*.off $(B)/meshes/$$*__cgal-$(1).part.mesh $(CGAL_$(1)) > $(B)/meshes/$$*__cgal-$(1).log 2>&1; rc=$$$$?; \
	if [ $$$$rc -eq 0 ]; then mv $(B)/meshes/$$*__cgal-$(1).part.mesh $(B)/meshes/$$*__cgal-$(1).mesh; \
	else echo "FAILED exit $$$$rc: $$$$(tail -n 3 $(B)/meshes/$$*__cgal-$(1).log | tr '\n' ' ')" >> $$@.tmp; echo "mesh3 failed on $$*" >&2; fi
	@mv $$@.tmp $$@
endef
$(foreach v,$(CGAL_VARIANTS),$(eval $(call CGAL_RULE,$(v))))

# ---- 3. tetbound improve: one Table-1 row per mesh, failures included ------
$(RUNDIR)/rows/%.csv: $(B)/meshes/%.cmd $(TETBOUND) $(RUNDIR)/run.flags tools/improve_row.py
	@mkdir -p $(RUNDIR)/rows $(RUNDIR)/out $(RUNDIR)/logs $(RUNDIR)/plots
	@$(PY) tools/improve_row.py --row $@ --case $* --generator $(call gen_of,$*) --cmd-file $< \
	  --mesh $(call mesh_of,$*) --log $(RUNDIR)/logs/$*.log --timeout $(TIMEOUT) -- \
	  $(NICE) $(TETBOUND) improve $(call mesh_of,$*) -o $(RUNDIR)/out/$*.vtk \
	  -K $(K) --boundary $(BOUNDARY) --method $(METHOD) --plot $(RUNDIR)/plots/$*.svg --render $(RUNDIR)/plots/$*-mesh.png $(FLAGS)

table: $(RESULTS)/table1.md
$(RESULTS)/table1.md: $(ROWS) $(PEER_ROWS) tools/gather.py
	$(PY) tools/gather.py $(RESULTS) "# Table 1: tetbound $(RUN)\n\nSURFACES=$(SURFACES); TetGen variants $(TG_VARIANTS); CGAL variants $(CGAL_VARIANTS) at CGAL_SIZE=$(CGAL_SIZE). Generator command per row in table1.csv (generator_cmd).$(if $(PEERS), Peers on the same meshes: $(PEERS) (pipelines/peers.mk; exact call in the tool column).)" $(ROWS) $(PEER_ROWS)
	@cat $@

# ---- 4. peers (PEERS=...): rules in peers.mk, rows in $(B)/peers/rows/CASE__PEER.csv.

clean:
	rm -rf build

FORCE:
