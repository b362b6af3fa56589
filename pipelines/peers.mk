# peers.mk -- other optimisers on the same meshes, one Table-1 row each (included by Makefile).
#
#   make peers PEERS="tetgen-O gmsh-opt gmsh-relocate"    # rows in $(B)/peers/rows/
#   make table PEERS="tetgen-O tetgen-qO gmsh-opt gmsh-relocate gmsh-netgen"
#                                                         # ... and next to tetbound's in table1
#
# A peer row is $(B)/peers/rows/CASE__PEER.csv, written by tools/peer_row.py, which runs the
# peer on the mesh of CASE ($(B)/meshes/), measures whether it kept the connectivity (same
# vertex ids and the same set of tets), and takes K / dihedral angles / inverted counts from
# `tetbound quality` on the peer's input and output. Peer rows do not depend on K, BOUNDARY,
# METHOD or FLAGS, so every tetbound run directory shares them. PEERS is empty by default, so
# `make small` / `make table` are unchanged unless PEERS is set. PEER_TIMEOUT (default
# TIMEOUT) and PEER_MEM_MB (default 4096, address-space limit) bound each peer process.
#
# The peers (measured on hand/femur, see results/README.md, section "Peers"):
#   tetgen-O       tetgen -rqS0O9/7: TetGen's own mesh optimisation. With -r alone TetGen 1.5
#                  sets the optimisation level to 0 (and without -q it only targets dihedral
#                  angles > 179.999 deg), so -q is needed; S0 forbids Steiner points. It always
#                  flips before smoothing, so it never keeps the connectivity once it acts.
#   tetgen-qO      tetgen -rq1.2O9/7: quality refinement + optimisation, what TetGen users run;
#                  adds Steiner points; may refine without end (PEER_MEM_MB caps its memory).
#   gmsh-opt       gmsh's default tetrahedral optimiser (swaps + relocation of tets with
#                  quality < Mesh.OptimizeThreshold = 0.3), called as
#                  gmsh.model.mesh.optimize("", force=True) through libgmsh.
#   gmsh-relocate  the same with "Relocate3D": moves interior vertices only, keeps connectivity.
#   gmsh-netgen    "Netgen": not compiled into Debian's gmsh 4.8 -> an error row saying so.
# Why not `gmsh IN.msh -optimize` or a .geo `OptimizeMesh`: a mesh read from .msh lives on a
# discrete volume, and gmsh's optimisers skip discrete volumes unless force=True, which only
# the API offers (the optimiser then "returns" in 1e-4 s). peer_row.py also rewrites the .msh
# so boundary nodes sit on the surface entity (tetbound convert puts every node on the volume,
# and Relocate3D then moves boundary nodes and inverts tets).

PEERS        ?=
PEER_TIMEOUT ?= $(TIMEOUT)
PEER_MEM_MB  ?= 4096
PEERS_ALL    := tetgen-O tetgen-qO gmsh-opt gmsh-relocate gmsh-netgen

# PEER_<name> = KIND ARGS  (KIND tetgen: its switches; KIND gmsh: METHOD NITER, "default" = "")
PEER_tetgen-O       ?= tetgen -rqS0O9/7
PEER_tetgen-qO      ?= tetgen -rq1.2O9/7
PEER_gmsh-opt       ?= gmsh default 1
PEER_gmsh-relocate  ?= gmsh Relocate3D 1
PEER_gmsh-netgen    ?= gmsh Netgen 1

PEERDIR   := $(B)/peers
PEER_ROWS := $(foreach p,$(PEERS),$(CASES:%=$(PEERDIR)/rows/%__$(p).csv))

.PHONY: peers
peers: $(PEER_ROWS)
	@$(if $(PEERS),echo "peer rows: $(PEERDIR)/rows/ ($(words $(PEER_ROWS)) rows)",\
	  echo "set PEERS, e.g. make peers PEERS=\"$(PEERS_ALL)\"" >&2; exit 1)

$(PEERDIR)/flags/%.flags: FORCE
	@$(if $(PEER_$*),,echo "error: unknown peer '$*' (known: $(PEERS_ALL); or define PEER_$*)" >&2; exit 1)
	@mkdir -p $(@D); { echo '$(PEER_$*)'; \
	  case '$(word 1,$(PEER_$*))' in \
	    tetgen) echo "tetgen $$(dpkg-query -W -f='$${Version}' tetgen 2>/dev/null)";; \
	    gmsh)   echo "gmsh $$(dpkg-query -W -f='$${Version}' libgmsh4.8 gmsh 2>/dev/null)";; \
	  esac; } > $@.tmp; cmp -s $@.tmp $@ && rm $@.tmp || mv $@.tmp $@

define PEER_RULE
$(PEERDIR)/rows/%__$(1).csv: $(B)/meshes/%.cmd $(TETBOUND) $(PEERDIR)/flags/$(1).flags tools/peer_row.py tools/improve_row.py
	@$$(call need,$(word 1,$(PEER_$(1))),$(word 1,$(PEER_$(1))))
	@mkdir -p $(PEERDIR)/rows $(PEERDIR)/logs $(PEERDIR)/work
	@$(PY) tools/peer_row.py --row $$@ --case $$* --generator $$(call gen_of,$$*) --cmd-file $$< \
	  --mesh $$(call mesh_of,$$*) --peer $(1) --kind $(word 1,$(PEER_$(1))) \
	  --args='$(wordlist 2,99,$(PEER_$(1)))' --work $(PEERDIR)/work/$$*__$(1) \
	  --log $(PEERDIR)/logs/$$*__$(1).log --tetbound $(TETBOUND) --timeout $(PEER_TIMEOUT) \
	  --nice '$(NICE)' --mem-mb $(PEER_MEM_MB)
endef
$(foreach p,$(PEERS),$(eval $(call PEER_RULE,$(p))))
