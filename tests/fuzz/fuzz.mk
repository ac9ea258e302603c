#---------------------------------------------------------------- fuzzing (README "Fuzzing")
# make fuzz [FUZZ_SECONDS=N]  builds every libFuzzer target and runs each N seconds (default 60)
#                             from its corpus in the tree -> build/fuzz/fuzz.json
# make fuzz-smoke             each target over its seed corpus plus FUZZ_SMOKE_SECONDS of
#                             fuzzing (part of make test)
# make fuzz-cli               tests/fuzz/cli_fuzz.py: random argument vectors for every tool,
#                             built with ASan+UBSan (part of fuzz-smoke and fuzz)
# make fuzz-build             the targets alone (build/fuzz/bin/fuzz-NAME)
#
# The targets are built with clang-15 under libFuzzer, ASan and UBSan; the project's sources
# they reach are compiled the same way from the Makefile's own lists (CORE_SRCS, HAL_SRCS,
# SIM_SRCS, LCM_GEN_C, TOOLLIB_SRCS) into archives of their own, so a target links only what
# it calls. The tools of fuzz-cli are linked from the same objects.
FZ          := $(B)/fuzz
FUZZ_SECONDS ?= 60
FUZZ_SMOKE_SECONDS ?= 3
FUZZ_CC     := clang-15
FUZZ_CXX    := clang++-15
# Every UBSan report stops the target: -fno-sanitize-recover, and halt_on_error (tests/fuzz/run_fuzz.py)
# for signed overflow, which is built recoverable so that tests/fuzz/ubsan.supp can name a known one.
FUZZ_SAN    := -fsanitize=address,undefined -fno-sanitize-recover=all -fsanitize-recover=signed-integer-overflow \
               -fno-omit-frame-pointer
FUZZ_OPT    := -O1 -g $(FUZZ_SAN) -fsanitize=fuzzer-no-link
FUZZ_INC    := -Itools -Itests/fuzz

FUZZ_TARGETS := scenario conf_camera can_loopback co_master drive402 lcm pil_wire plant_cli
FUZZ_SRCS_scenario     := tests/fuzz/fuzz_scenario.c
FUZZ_SRCS_conf_camera  := tests/fuzz/fuzz_conf_camera.c
FUZZ_SRCS_can_loopback := tests/fuzz/fuzz_can_loopback.c
FUZZ_SRCS_co_master    := tests/fuzz/fuzz_co_master.c tests/fuzz/fuzz_bus.c
FUZZ_SRCS_drive402     := tests/fuzz/fuzz_drive402.c tests/fuzz/fuzz_bus.c
FUZZ_SRCS_lcm          := tests/fuzz/fuzz_lcm.c
FUZZ_SRCS_pil_wire     := tests/fuzz/fuzz_pil_wire.c
FUZZ_SRCS_plant_cli    := tests/fuzz/fuzz_plant_cli.c

# The objects depend on the flags: $(FZ)/flags.txt changes when they do.
FZ_FLAGS_FILE := $(FZ)/flags.txt
ifeq ($(filter clean,$(MAKECMDGOALS)),)
$(shell mkdir -p $(FZ) && echo '$(FUZZ_OPT) $(FUZZ_INC)' | cmp -s - $(FZ_FLAGS_FILE) || echo '$(FUZZ_OPT) $(FUZZ_INC)' > $(FZ_FLAGS_FILE))
endif

fz_obj = $(patsubst %.c,$(FZ)/obj/%.o,$(filter %.c,$(1))) $(patsubst %.cpp,$(FZ)/obj/%.o,$(filter %.cpp,$(1)))

$(FZ)/obj/tests/fuzz/%.o: tests/fuzz/%.c $(FZ_FLAGS_FILE) | deps $(LCM_GEN_H)
	@mkdir -p $(@D)
	nice $(FUZZ_CC) -std=c11 $(CWARN) $(FPFLAGS) $(FUZZ_OPT) $(CORE_INC) -Ihal -I$(LCM_GEN_DIR) -Isim $(FUZZ_INC) -MMD -MP -c $< -o $@
$(FZ)/obj/%.o: %.c $(FZ_FLAGS_FILE) | deps $(LCM_GEN_H)
	@mkdir -p $(@D)
	nice $(FUZZ_CC) -std=c11 $(CWARN) $(FPFLAGS) $(FUZZ_OPT) $(CORE_INC) $(call outer_inc,$<) -MMD -MP -c $< -o $@
$(FZ)/obj/gen/%.o: $(LCM_GEN_DIR)/%.c $(FZ_FLAGS_FILE) | deps
	@mkdir -p $(@D)
	nice $(FUZZ_CC) -std=c11 $(CWARN) -Wno-missing-prototypes -Wno-unused-parameter $(FUZZ_OPT) -I$(LCM_GEN_DIR) -c $< -o $@
$(FZ)/obj/%.o: %.cpp $(FZ_FLAGS_FILE) | deps $(LCM_GEN_H)
	@mkdir -p $(@D)
	nice $(FUZZ_CXX) -std=c++17 $(CXXWARN) $(FUZZ_OPT) $(CORE_INC) -Ihal -Isim -I$(LCM_GEN_DIR) -isystem /usr/include/opencv4 -MMD -MP -c $< -o $@

FZ_CORE_A  := $(FZ)/lib/libcore.a
FZ_HAL_A   := $(FZ)/lib/libhal.a
FZ_SIM_A   := $(FZ)/lib/libsim.a
FZ_TOOLS_A := $(FZ)/lib/libtools.a
FZ_LIBS    := $(FZ_TOOLS_A) $(FZ_SIM_A) $(FZ_HAL_A) $(FZ_CORE_A)
$(FZ_CORE_A): $(call fz_obj,$(CORE_SRCS) $(LAREF_SRC))
$(FZ_HAL_A): $(call fz_obj,$(HAL_SRCS)) $(patsubst $(LCM_GEN_DIR)/%.c,$(FZ)/obj/gen/%.o,$(LCM_GEN_C))
$(FZ_SIM_A): $(call fz_obj,$(SIM_SRCS))
$(FZ_TOOLS_A): $(call fz_obj,$(TOOLLIB_SRCS))
$(FZ_LIBS):
	@mkdir -p $(@D); rm -f $@; ar rcs $@ $^
FZ_LINK_LIBS := -Wl,--start-group $(FZ_LIBS) -Wl,--end-group $(SYS_LIBS)

define fuzz_target_rules
$(FZ)/bin/fuzz-$(1): $(call fz_obj,$(FUZZ_SRCS_$(1))) $(FZ_LIBS)
	@mkdir -p $$(@D)
	$(FUZZ_CXX) -fsanitize=fuzzer,address,undefined -o $$@ $(call fz_obj,$(FUZZ_SRCS_$(1))) $(FZ_LINK_LIBS)
FUZZ_BINS += $(FZ)/bin/fuzz-$(1)
endef
$(foreach t,$(FUZZ_TARGETS),$(eval $(call fuzz_target_rules,$(t))))

# The tools for fuzz-cli, with ASan and UBSan (no libFuzzer: they keep their own main), two
# levels below the tree like build/bin, where lindy-run and lindy-observe find tools/*.py.
FUZZ_CLI_TOOLS := $(TOOLS) lindy_ctl lindy_plant
fz_cli_main = $(if $(filter lindy_plant,$(1)),$(SIM_MAIN),$(if $(filter lindy_ctl,$(1)),tools/lindy_ctl.c,tools/$(1).c))
define fuzz_cli_rules
$(B)/fuzz-cli/$(subst _,-,$(1)): $(call fz_obj,$(call fz_cli_main,$(1))) $(FZ_LIBS)
	@mkdir -p $$(@D)
	$(FUZZ_CXX) $(FUZZ_SAN) -o $$@ $(call fz_obj,$(call fz_cli_main,$(1))) $(FZ_LINK_LIBS)
FUZZ_CLI_BINS += $(B)/fuzz-cli/$(subst _,-,$(1))
endef
$(foreach t,$(FUZZ_CLI_TOOLS),$(eval $(call fuzz_cli_rules,$(t))))

FUZZ_RUN := /usr/bin/python3 tests/fuzz/run_fuzz.py --bin $(FZ)/bin --out $(FZ) --targets '$(FUZZ_TARGETS)'
FUZZ_CLI_RUN := /usr/bin/python3 tests/fuzz/cli_fuzz.py --bin $(B)/fuzz-cli

# The seeds of the lcm and pil_wire corpora (tests/fuzz/gen_seeds.c) and of the others
# (tests/fuzz/gen_corpus.py); the output is kept in the tree, so this runs only when the
# message types or the wire change.
$(FZ)/bin/gen-seeds: $(call fz_obj,tests/fuzz/gen_seeds.c) $(FZ_LIBS)
	@mkdir -p $(@D)
	$(FUZZ_CXX) $(FUZZ_SAN) -o $@ $(call fz_obj,tests/fuzz/gen_seeds.c) $(FZ_LINK_LIBS)
fuzz-seeds: $(FZ)/bin/gen-seeds
	$(FZ)/bin/gen-seeds tests/fuzz/corpus
	/usr/bin/python3 tests/fuzz/gen_corpus.py tests/fuzz/corpus

.PHONY: fuzz fuzz-smoke fuzz-build fuzz-cli fuzz-seeds
fuzz-build: deps $(FUZZ_BINS)
fuzz: fuzz-build $(FUZZ_CLI_BINS)
	$(FUZZ_RUN) --seconds $(FUZZ_SECONDS)
	$(FUZZ_CLI_RUN) --runs 2000 --json $(FZ)/cli.json
fuzz-smoke: fuzz-build $(FUZZ_CLI_BINS)
	@$(FUZZ_RUN) --seconds $(FUZZ_SMOKE_SECONDS) --smoke
	@$(FUZZ_CLI_RUN) --runs 150 --json $(FZ)/cli-smoke.json
fuzz-cli: $(FUZZ_CLI_BINS)
	$(FUZZ_CLI_RUN) --runs 2000 --json $(FZ)/cli.json

-include $(shell find $(FZ)/obj -name '*.d' 2>/dev/null)
