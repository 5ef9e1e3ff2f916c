# make -j recipe for many clips (docs/batch.md): one target per clip, so make runs as many
# dvs_run at once as -j allows and, rerun, only the clips whose output is missing or older than
# the clip.
#
#   make -f tools/batch/Makefile -j4 CLIPS=clips OUT=out [DVS_RUN=build/tools/dvs_run] [ARGS=...]
#
# CLIPS is searched for *.mp4 / *.mov at any depth, in any case (camera names are GX010001.MP4;
# each with its sensor log beside it or inside it, as a GoPro's).
CLIPS ?= clips
OUT ?= out
ARGS ?=
BATCH_DIR := $(dir $(lastword $(MAKEFILE_LIST)))
export DVS_RUN

videos := $(shell find $(CLIPS) -type f \( -iname '*.mp4' -o -iname '*.mov' \) | sort)
# $(OUT)/STEM_stabilized.mp4 for each clip; the rule below finds the clip again from its stem.
targets := $(foreach v,$(videos),$(OUT)/$(basename $(notdir $(v)))_stabilized.mp4)

.PHONY: all
all: $(targets)

define clip_rule
$(OUT)/$(basename $(notdir $(1)))_stabilized.mp4: $(1)
	@rm -f $$@
	@$(BATCH_DIR)stabilize_one.sh $(1) $(OUT) $(ARGS)
endef
$(foreach v,$(videos),$(eval $(call clip_rule,$(v))))
