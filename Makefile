# lindy — top-level build. GNU make; all outputs go to build/.
#
#   make deps    install the missing Debian packages (idempotent)
#   make build   libraries, tools and test programs
#   make test    core-rule checks + every test, plain and under ASan/UBSan,
#                with both linear-algebra backends
#   make bench   benchmarks -> build/bench/bench.json
#   make run     the main demo
#   make clean
#
# LA=ref|eigen selects the linear-algebra backend that build/bin/ tools link.

LA := $(or $(LA),ref)
comma := ,
ifneq ($(filter-out ref eigen,$(LA)),)
$(error LA must be 'ref' or 'eigen', not '$(LA)')
endif

B := build
CC  ?= gcc
CXX ?= g++

# Debian packages this tree needs. `make deps` installs only the missing ones.
DEB_PKGS := build-essential binutils libeigen3-dev libcmocka-dev pkg-config python3 \
            libmujoco-dev liblcm-dev liblcm-bin libopencv-core-dev libopencv-imgproc-dev \
            python3-numpy python3-matplotlib rt-tests \
            gcc-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-dev qemu-system-arm \
            qemu-system-x86 busybox-static cpio xz-utils can-utils iproute2 python3-venv \
            clang-15 libfuzzer-15-dev

WARN      := -Wall -Wextra -Werror -Wshadow -Wstrict-prototypes -Wmissing-prototypes
CWARN     := $(WARN)
CXXWARN   := -Wall -Wextra -Werror -Wshadow
# -ffp-contract=off keeps host and target results bit-comparable (no FMA contraction).
FPFLAGS   := -ffp-contract=off
CORE_INC  := -Icore
# The layers (README "Layers"): core <- hal <- the firmware app (tools/lindy_ctl.c, tools/ctl/);
# the plant (sim/) and the other tools stand beside them. tools/pil/ is the app's processor-in-the-loop link. The core sees only itself; hal/ and
# the firmware app see the core, hal/ and the LCM types but not sim/; the rest sees all.
FW_APP_SRCS := tools/lindy_ctl.c $(sort $(wildcard tools/ctl/*.c tools/pil/*.c))
no_sim_file = $(filter hal/% $(FW_APP_SRCS),$(1))
outer_inc = $(if $(filter core/%,$(1)),,-Ihal -I$(LCM_GEN_DIR) $(if $(call no_sim_file,$(1)),,-Isim))
OPT_rel   := -O2 -g
OPT_asan  := -O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=all
OPT_float := -O2 -g -DLINDY_REAL_FLOAT
LDX_asan  := -fsanitize=address,undefined
EIGEN_FLAGS := -isystem /usr/include/eigen3 -DEIGEN_NO_MALLOC -DEIGEN_NO_IO -DEIGEN_DONT_VECTORIZE \
               -DEIGEN_MPL2_ONLY -include core/la/la_eigen_config.h
CXXCORE   := -std=c++17 -fno-exceptions -fno-rtti -fno-threadsafe-statics -fno-use-cxa-atexit

VARIANTS := rel asan float
BACKENDS := ref eigen

CORE_SRCS := $(sort $(wildcard core/*.c core/*/*.c))
CORE_SRCS := $(filter-out core/la/la_ref.c,$(CORE_SRCS))
LAREF_SRC := core/la/la_ref.c
LAEIG_SRC := core/la/la_eigen.cpp
HARNESS_SRCS := $(sort $(wildcard tests/harness/*.c))
TEST_SRCS := $(sort $(wildcard tests/core/test_*.c))
TESTS     := $(patsubst tests/core/%.c,%,$(TEST_SRCS))
# The float build (the scalar type of the M4F target) runs the tests written
# for either scalar type; the others assume double precision.
FLOAT_TESTS := test_model test_kin test_idm test_traj test_traj_circle test_camera test_edge_fit test_ee_rate
TESTS_rel   := $(TESTS)
TESTS_asan  := $(TESTS)
TESTS_float := $(filter $(FLOAT_TESTS),$(TESTS))
# hal/ and sim/ (OS-facing code and the plant) and the LCM types they share
LCM_TYPES   := $(sort $(wildcard hal/lcmtypes/*.lcm))
LCM_GEN_DIR := $(B)/gen/lcmtypes
LCM_GEN_C   := $(patsubst hal/lcmtypes/%.lcm,$(LCM_GEN_DIR)/lindy_%.c,$(LCM_TYPES))
LCM_GEN_H   := $(LCM_GEN_C:.c=.h)
HAL_SRCS  := $(sort $(wildcard hal/*.c hal/*/*.c))
SIM_MAIN  := sim/lindy_plant.c
SIM_SRCS  := $(filter-out $(SIM_MAIN),$(sort $(wildcard sim/*.c sim/*/*.c sim/*.cpp sim/*/*.cpp)))
HALSIM_TEST_SRCS := $(sort $(wildcard tests/hal/test_*.c tests/sim/test_*.c))
HALSIM_TESTS := $(patsubst tests/%.c,%,$(HALSIM_TEST_SRCS))
SYS_LIBS  := -lmujoco -llcm -lopencv_imgproc -lopencv_core -lm -lpthread
TOOL_SRCS := $(sort $(wildcard tools/*.c))
TOOLS     := $(filter-out lindy_ctl,$(patsubst tools/%.c,%,$(TOOL_SRCS)))
# Modules the tools share (scenario keys, metrics), one folder per concern.
TOOLLIB_SRCS := $(sort $(wildcard tools/*/*.c))

obj = $(patsubst %.c,$(B)/obj/$(1)/%.o,$(filter %.c,$(2))) $(patsubst %.cpp,$(B)/obj/$(1)/%.o,$(filter %.cpp,$(2)))
core_objs  = $(call obj,$(1),$(CORE_SRCS))
laref_objs = $(call obj,$(1),$(LAREF_SRC))
laeig_objs = $(call obj,$(1),$(LAEIG_SRC))
la_objs    = $(if $(filter eigen,$(2)),$(call laeig_objs,$(1)),$(call laref_objs,$(1)))

.PHONY: all deps build test bench run clean check-core test-vm jitter vm faults
.DEFAULT_GOAL := build
all: build

#---------------------------------------------------------------- deps
deps:
	@missing=""; for p in $(DEB_PKGS); do \
	  dpkg-query -W -f='$${Status}\n' $$p 2>/dev/null | grep -q '^install ok installed$$' || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "deps: installing:$$missing"; \
	  SUDO=""; [ "$$(id -u)" -eq 0 ] || SUDO=sudo; \
	  $$SUDO apt-get -o DPkg::Lock::Timeout=900 update -q && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get -o DPkg::Lock::Timeout=900 install -y -q --no-install-recommends $$missing \
	  || { echo "deps: apt-get failed for:$$missing" >&2; exit 1; }; \
	else echo "deps: all $(words $(DEB_PKGS)) Debian packages present"; fi

#---------------------------------------------------------------- compile rules
define variant_rules
$(B)/obj/$(1)/%.o: %.c | deps $(LCM_GEN_H)
	@mkdir -p $$(@D)
	$(CC) -std=c11 $(CWARN) $(FPFLAGS) $(OPT_$(1)) $(CORE_INC) $$(call outer_inc,$$<) -MMD -MP -c $$< -o $$@
$(B)/obj/$(1)/gen/%.o: $(LCM_GEN_DIR)/%.c | deps
	@mkdir -p $$(@D)
	$(CC) -std=c11 $(CWARN) -Wno-missing-prototypes -Wno-unused-parameter $(OPT_$(1)) -I$(LCM_GEN_DIR) -c $$< -o $$@
$(B)/obj/$(1)/core/%.o: core/%.cpp | deps
	@mkdir -p $$(@D)
	$(CXX) $(CXXCORE) $(CXXWARN) $(FPFLAGS) $(OPT_$(1)) $(CORE_INC) $(EIGEN_FLAGS) -MMD -MP -c $$< -o $$@
$(B)/obj/$(1)/tests/%.o: tests/%.cpp | deps $(LCM_GEN_H)
	@mkdir -p $$(@D)
	$(CXX) -std=c++17 $(CXXWARN) $(OPT_$(1)) $(CORE_INC) -Isim -isystem /usr/include/opencv4 -MMD -MP -c $$< -o $$@
$(B)/obj/$(1)/sim/%.o: sim/%.cpp | deps $(LCM_GEN_H)
	@mkdir -p $$(@D)
	$(CXX) -std=c++17 $(CXXWARN) $(OPT_$(1)) $(CORE_INC) -Ihal -Isim -I$(LCM_GEN_DIR) -isystem /usr/include/opencv4 -MMD -MP -c $$< -o $$@
endef
$(foreach v,$(VARIANTS),$(eval $(call variant_rules,$(v))))

# Test programs: one per (variant, backend, test).
define test_rules
$(B)/test/$(1)/$(2)/$(3): $(call obj,$(1),tests/core/$(3).c $(HARNESS_SRCS)) $(call core_objs,$(1)) $(call la_objs,$(1),$(2))
	@mkdir -p $$(@D)
	$(CXX) $(LDX_$(1)) -o $$@ $$^ -lcmocka -lm
TEST_BINS += $(B)/test/$(1)/$(2)/$(3)
endef
$(foreach v,$(VARIANTS),$(foreach be,$(BACKENDS),$(foreach t,$(TESTS_$(v)),$(eval $(call test_rules,$(v),$(be),$(t))))))

#---------------------------------------------------------------- LCM types
# --c-no-pubsub: the generated _publish mallocs an encode buffer per call, so
# hal/ publishes by encoding into static buffers instead.
$(LCM_GEN_DIR)/lindy_%.c $(LCM_GEN_DIR)/lindy_%.h: hal/lcmtypes/%.lcm | deps
	@mkdir -p $(LCM_GEN_DIR)
	lcm-gen -c --c-no-pubsub --c-cpath $(LCM_GEN_DIR) --c-hpath $(LCM_GEN_DIR) $<

.SECONDARY: $(LCM_GEN_C) $(LCM_GEN_H)

#---------------------------------------------------------------- libraries
LIB_CORE := $(B)/lib/liblindy_core.a
LIB_EIG  := $(B)/lib/liblindy_la_eigen.a
$(LIB_CORE): $(call core_objs,rel) $(call laref_objs,rel)
	@mkdir -p $(@D); rm -f $@; ar rcs $@ $^
$(LIB_EIG): $(call laeig_objs,rel)
	@mkdir -p $(@D); rm -f $@; ar rcs $@ $^
hal_objs = $(call obj,$(1),$(HAL_SRCS)) $(patsubst $(LCM_GEN_DIR)/%.c,$(B)/obj/$(1)/gen/%.o,$(LCM_GEN_C))
sim_objs = $(call obj,$(1),$(SIM_SRCS))
LIB_HAL := $(B)/lib/liblindy_hal.a
LIB_SIM := $(B)/lib/liblindy_sim.a
$(LIB_HAL): $(call hal_objs,rel)
	@mkdir -p $(@D); rm -f $@; ar rcs $@ $^
$(LIB_SIM): $(call sim_objs,rel)
	@mkdir -p $(@D); rm -f $@; ar rcs $@ $^
LIB_TOOLS := $(B)/lib/liblindy_tools.a
$(LIB_TOOLS): $(call obj,rel,$(TOOLLIB_SRCS))
	@mkdir -p $(@D); rm -f $@; ar rcs $@ $^

# Tools link the core archive; with LA=eigen the Eigen archive is linked whole
# first, so its lindy_la_* definitions win over the reference ones.
TOOL_LA_LINK := $(if $(filter eigen,$(LA)),-Wl$(comma)--whole-archive $(LIB_EIG) -Wl$(comma)--no-whole-archive)
# Switching LA relinks the tools: the stamp's name carries the choice.
LA_STAMP := $(B)/.la-$(LA)
$(LA_STAMP):
	@mkdir -p $(B); rm -f $(B)/.la-*; touch $@
define tool_rules
$(B)/bin/$(subst _,-,$(1)): $(B)/obj/rel/tools/$(1).o $(LIB_TOOLS) $(LIB_SIM) $(LIB_HAL) $(LIB_CORE) $(LIB_EIG) $(LA_STAMP)
	@mkdir -p $$(@D)
	$(CXX) -o $$@ $(B)/obj/rel/tools/$(1).o $(LIB_TOOLS) $(LIB_SIM) $(LIB_HAL) $(TOOL_LA_LINK) $(LIB_CORE) $(SYS_LIBS)
TOOL_BINS += $(B)/bin/$(subst _,-,$(1))
endef
$(foreach t,$(TOOLS),$(eval $(call tool_rules,$(t))))

# The firmware app links the core and hal/ only: no sim/ object, no MuJoCo, no OpenCV. The link
# line is kept beside the binary for tests/check_firmware.sh.
FW_LIBS := -llcm -lm -lpthread
FW_LINK  = $(CXX) -o $(B)/bin/lindy-ctl $(call obj,rel,$(FW_APP_SRCS)) $(LIB_HAL) $(TOOL_LA_LINK) $(LIB_CORE) $(FW_LIBS)
$(B)/bin/lindy-ctl: $(call obj,rel,$(FW_APP_SRCS)) $(LIB_HAL) $(LIB_CORE) $(LIB_EIG) $(LA_STAMP)
	@mkdir -p $(@D)
	$(FW_LINK)
	@echo '$(FW_LINK)' > $@.link
TOOL_BINS += $(B)/bin/lindy-ctl

# The plant process.
ifneq ($(wildcard $(SIM_MAIN)),)
$(B)/bin/lindy-plant: $(B)/obj/rel/$(SIM_MAIN:.c=.o) $(LIB_SIM) $(LIB_HAL) $(LIB_CORE)
	@mkdir -p $(@D)
	$(CXX) -o $@ $< $(LIB_SIM) $(LIB_HAL) $(LIB_CORE) $(SYS_LIBS)
TOOL_BINS += $(B)/bin/lindy-plant
endif

# hal/ and sim/ tests: plain and sanitized builds with the reference backend.
define halsim_test_rules
$(B)/test/$(1)/$(2): $(call obj,$(1),tests/$(2).c $(HARNESS_SRCS)) $(call sim_objs,$(1)) $(call hal_objs,$(1)) $(call core_objs,$(1)) $(call laref_objs,$(1))
	@mkdir -p $$(@D)
	$(CXX) $(LDX_$(1)) -o $$@ $$^ -lcmocka $(SYS_LIBS)
TEST_BINS += $(B)/test/$(1)/$(2)
endef
$(foreach v,rel asan,$(foreach t,$(HALSIM_TESTS),$(eval $(call halsim_test_rules,$(v),$(t)))))

# Unit tests of the tools' own modules (tests/tools/test_*.c), plain and sanitized: each
# links the modules it names in TOOLTEST_MODS_<test> besides hal/, sim/ and the core.
TOOLTEST_SRCS := $(sort $(wildcard tests/tools/test_*.c))
TOOLTEST_MODS_test_nearest := tools/observe/nearest.c tools/observe/observe_metrics.c
TOOLTEST_MODS_test_calib := tools/calibrate/calib_la.c tools/calibrate/calib_set.c tools/calibrate/calib_linear.c \
                            tools/calibrate/calib_refine.c tools/calibrate/calib_select.c tools/calibrate/calib_c2f.c
define tooltest_rules
$(B)/test/$(1)/tools/$(2): $(call obj,$(1),tests/tools/$(2).c $(HARNESS_SRCS) $(TOOLTEST_MODS_$(2))) $(call sim_objs,$(1)) $(call hal_objs,$(1)) $(call core_objs,$(1)) $(call laref_objs,$(1))
	@mkdir -p $$(@D)
	$(CXX) $(LDX_$(1)) -o $$@ $$^ -lcmocka $(SYS_LIBS)
TEST_BINS += $(B)/test/$(1)/tools/$(2)
endef
$(foreach v,rel asan,$(foreach t,$(patsubst tests/tools/%.c,%,$(TOOLTEST_SRCS)),$(eval $(call tooltest_rules,$(v),$(t)))))

# lindy_model_init against capacities below the robots' needs (the defaults
# hold the worst case, which init never exceeds): the robot module alone,
# compiled with the test's capacities.
CAP_FLAGS := -DLINDY_MAX_KE=12 -DLINDY_MAX_COMP=11
CAP_SRCS  := tests/core/capacity/test_model_capacity.c $(HARNESS_SRCS) $(sort $(wildcard core/robot/*.c)) core/lindy_status.c
CAP_HDRS  := $(wildcard core/*.h core/robot/*.h tests/harness/*.h)
define cap_test_rules
$(B)/test/$(1)/capacity/test_model_capacity: $(CAP_SRCS) $(CAP_HDRS) | deps
	@mkdir -p $$(@D)
	$(CC) -std=c11 $(CWARN) $(FPFLAGS) $(OPT_$(1)) $(CAP_FLAGS) $(CORE_INC) $(LDX_$(1)) -o $$@ $(CAP_SRCS) -lcmocka -lm
TEST_BINS += $(B)/test/$(1)/capacity/test_model_capacity
endef
$(foreach v,rel asan,$(eval $(call cap_test_rules,$(v))))

# The benchmark links each backend explicitly, so one run compares both.
BENCH_SRCS := $(sort $(wildcard tests/bench/*.c))
define bench_rules
$(B)/bench/bench-core-$(1): $(call obj,rel,$(BENCH_SRCS)) $(call core_objs,rel) $(call la_objs,rel,$(1))
	@mkdir -p $$(@D)
	$(CXX) -o $$@ $$^ -lm
BENCH_BINS += $(B)/bench/bench-core-$(1)
endef
$(foreach be,$(BACKENDS),$(eval $(call bench_rules,$(be))))

# The plant benchmark (physics step, lockstep real-time factor).
PLANT_BENCH_SRCS := $(sort $(wildcard tests/bench/plant/*.c))
$(B)/bench/bench-plant: $(call obj,rel,$(PLANT_BENCH_SRCS)) $(LIB_SIM) $(LIB_HAL) $(LIB_CORE)
	@mkdir -p $(@D)
	$(CXX) -o $@ $(call obj,rel,$(PLANT_BENCH_SRCS)) $(LIB_SIM) $(LIB_HAL) $(LIB_CORE) $(SYS_LIBS)
BENCH_BINS += $(B)/bench/bench-plant

# The camera benchmark (one 48 x 48 ROI with 4 sub-exposures, blur and noise).
CAMERA_BENCH_SRCS := $(sort $(wildcard tests/bench/camera/*.c))
$(B)/bench/bench-camera: $(call obj,rel,$(CAMERA_BENCH_SRCS)) $(LIB_SIM) $(LIB_HAL) $(LIB_CORE)
	@mkdir -p $(@D)
	$(CXX) -o $@ $(call obj,rel,$(CAMERA_BENCH_SRCS)) $(LIB_SIM) $(LIB_HAL) $(LIB_CORE) $(SYS_LIBS)
BENCH_BINS += $(B)/bench/bench-camera

# The observer benchmark (edge fit per 48 x 48 ROI, beside OpenCV Canny + fitLine).
OBS_BENCH_SRCS := $(sort $(wildcard tests/bench/observer/*.c tests/bench/observer/*.cpp))
OBS_BENCH_OBJS := $(call obj,rel,$(OBS_BENCH_SRCS))
$(B)/bench/bench-observer: $(OBS_BENCH_OBJS) $(LIB_SIM) $(LIB_HAL) $(LIB_CORE)
	@mkdir -p $(@D)
	$(CXX) -o $@ $(OBS_BENCH_OBJS) $(LIB_SIM) $(LIB_HAL) $(LIB_CORE) $(SYS_LIBS)
BENCH_BINS += $(B)/bench/bench-observer

# The forger of tests/tools/run_supervise_test.sh: the LCM messages a hostile program on the host could publish.
$(B)/test/tools/lcm-forge: $(B)/obj/rel/tests/tools/lcm_forge.o $(LIB_HAL) $(LIB_CORE)
	@mkdir -p $(@D)
	$(CXX) -o $@ $< $(LIB_HAL) $(LIB_CORE) -llcm -lm -lpthread
build: $(B)/test/tools/lcm-forge

build: deps $(LIB_CORE) $(LIB_EIG) $(LIB_HAL) $(LIB_SIM) $(TOOL_BINS) $(TEST_BINS) $(BENCH_BINS)

#---------------------------------------------------------------- checks and runs
check-core: $(LIB_CORE) $(LIB_EIG)
	@bash tests/check_core_rules.sh $(LIB_CORE) $(LIB_EIG)

test: build
	@bash tests/check_core_rules.sh $(LIB_CORE) $(LIB_EIG)
	@bash tests/check_firmware.sh $(B)/bin/lindy-ctl $(LIB_SIM) $(B)/obj/rel
	@bash tests/run_tests.sh $(TEST_BINS)
	@bash tests/compare_backends.sh
	@bash tests/sim/plant_process_test.sh
	@bash tests/tools/observe_test.sh
	@bash tests/tools/replay_test.sh
	@bash tests/tools/ctl_test.sh
	@bash tests/tools/run_supervise_test.sh
	@bash tests/tools/realtime_test.sh
	@bash tests/tools/pycan_test.sh
	@/usr/bin/python3 tools/faults/campaign.py --plant-kinds --runs 11 --out $(B)/faults-smoke
	@$(MAKE) --no-print-directory test-port
	@$(MAKE) --no-print-directory test-pil
	@$(MAKE) --no-print-directory fuzz-smoke
	@bash tests/vm/vm_test.sh

bench: build
	@bash tests/bench/run_bench.sh $(B)/bench $(BENCH_BINS)

# The randomised fault campaign (README "Fault campaign"): FAULT_RUNS runs drawn from the fault
# kinds x time x duration x rate x target x motion x seed -> build/faults/campaign.json.
FAULT_RUNS ?= 190
faults: build
	/usr/bin/python3 tools/faults/campaign.py --runs $(FAULT_RUNS) --out $(B)/faults

# The whole-program allocation counter preloaded into lindy-ctl by tests/tools/ctl_test.sh.
$(B)/lib/liballoc_count.so: tests/harness/preload/alloc_preload.c
	@mkdir -p $(@D)
	$(CC) -std=c11 -Wall -Wextra -Werror -O2 -shared -fPIC -o $@ $<
build: $(B)/lib/liballoc_count.so

# The 10-minute real-time soak (README "Soak", tests/soak/soak.py): not part of make test.
.PHONY: soak
soak: deps $(B)/bin/lindy-run $(B)/bin/lindy-plant $(B)/bin/lindy-ctl
	/usr/bin/python3 tests/soak/soak.py --bin $(B)/bin --out $(B)/soak

# Wake-up jitter of the real-time demo beside cyclictest at the same period (tools/lindy_jitter.py).
jitter: build
	/usr/bin/python3 tools/lindy_jitter.py --out out/jitter

# The HIL demo: plant and controller processes, real time, about 10 s of the thesis circle.
# BUS=vm runs it over vcan0 inside the SocketCAN VM (for hosts without CAN),
# in lockstep: under TCG the VM runs at about 1/40 of real time.
run: build
ifeq ($(BUS),vm)
	@$(MAKE) --no-print-directory vm
	bash tools/vm/run_vm.sh -o out -t 1200 $(B)/bin/lindy-run scenarios/demo-circle.ini --lockstep --bus socketcan:vcan0 --out out/demo-vm
else
	$(B)/bin/lindy-run scenarios/demo-circle.ini --realtime --out out/demo
endif

# The SocketCAN VM (README "SocketCAN in a VM"): the Debian kernel, a busybox
# initramfs with can/vcan/9p, and the PyPI packages of the VM tests in a venv.
vm: deps
	@bash tools/vm/vm_setup.sh $(B)/vm
	@bash tools/vm/venv_setup.sh $(B)/venv

# The VM part of `make test` alone: SocketCAN transport tests, HIL over vcan0,
# the candump decoding and python-canopen against the emulated drive.
test-vm: build
	@bash tests/vm/vm_test.sh

clean:
	rm -rf $(B)

-include $(shell find $(B)/obj -name '*.d' 2>/dev/null)
-include $(shell find $(B)/port -name '*.d' 2>/dev/null)

#---------------------------------------------------------------- embedded port (tests/port/, README "Porting")
# make port        cross-builds the core for Cortex-M7 (double) and Cortex-M4F (float), each with the
#                  reference LA backend and the Eigen shim, runs the golden-vector images under QEMU
#                  and writes build/port/port.json (footprint, stack, instructions per cycle)
# make test-port   the same runs (all four images), as part of make test
PB := $(B)/port
ARM_CC  := arm-none-eabi-gcc
ARM_CXX := arm-none-eabi-g++
PORT_TARGETS  := m7 m4
PORT_VARIANTS := ref eigen
PORT_CPU_m7   := -mcpu=cortex-m7 -mfpu=fpv5-d16 -mfloat-abi=hard -mthumb
PORT_CPU_m4   := -mcpu=cortex-m4 -mfpu=fpv4-sp-d16 -mfloat-abi=hard -mthumb
PORT_REAL_m7  :=
PORT_REAL_m4  := -DLINDY_REAL_FLOAT
PORT_PREC_m7  := d
PORT_PREC_m4  := f
PORT_NAME_m7  := cortex-m7
PORT_NAME_m4  := cortex-m4
# -fno-short-enums: arm-none-eabi defaults to 1-byte enums, under which the
# core's range checks on enum options are always false (-Werror=type-limits);
# 4-byte enums keep the host's struct layout. The core passes no enum to newlib,
# so the mixed enum size at the link is harmless (--no-enum-size-warning).
PORT_OPT      := -g -fno-short-enums -ffunction-sections -fdata-sections -fstack-usage -fcallgraph-info=su
# Optimisation by where the cycle spends its instructions (the TCG plugin's
# profile of a RUN cycle on the M7): -O2, but -O3 on the M7 for the stages
# -O3 makes cheaper by 10 % or more (camera model, observer, kinematics, ROI
# prediction, IDM: their loops over 3- and 4-vectors unrolled, 20 % of the
# cycle's instructions in all), and -Os on both targets for what runs once or
# little per cycle (set-up, trajectory planning, supervision, the cycle's
# bookkeeping, FKM, the laws of the other control spaces, the test harness):
# the M7's budget is instructions, the M4F's flash.
PORT_HOT_SRCS  := core/vision/camera.c core/vision/observer.c core/vision/vvs_rows.c core/vision/roi_predict.c \
                  core/vision/edge_kin.c core/kin/kin.c core/kin/element.c core/kin/pose.c core/dyn/idm.c
PORT_COLD_SRCS := $(wildcard core/robot/*.c core/traj/*.c) core/ctrl/safety.c core/ctrl/ctc.c core/ctrl/ctc_dirs.c \
                  core/ctrl/ctc_edge.c core/cycle/cycle.c core/kin/fkm.c core/kin/leg_screw.c $(wildcard tests/port/*.c)
PORT_OPT_HOT_m7 := -O3
PORT_OPT_HOT_m4 := -O2
port_level = $(if $(filter $(2),$(PORT_HOT_SRCS)),$(PORT_OPT_HOT_$(1)),$(if $(filter $(2),$(PORT_COLD_SRCS)),-Os,-O2))
PORT_INC      := -Icore -Itests/port -I$(PB)/gen
# No heap on the target: any surviving reference to an allocator becomes an
# undefined __wrap_ symbol, so the link fails.
PORT_NOHEAP   := $(foreach s,malloc free calloc realloc _malloc_r _free_r _calloc_r _realloc_r \
                   _Znwj _Znaj _ZdlPv _ZdaPv _ZdlPvj _ZdaPvj _ZnwjRKSt9nothrow_t,-Wl,--wrap=$(s))
PORT_LINK     := -nostartfiles --specs=nosys.specs -T tests/port/mps2.ld -Wl,--gc-sections,--no-enum-size-warning $(PORT_NOHEAP)
PORT_HOST_OPT := -O2 -fno-tree-vectorize -fno-tree-slp-vectorize
# The firmware's capacities (README "Porting"): the Quattro's 12 motion-basis
# components, and an observer window of at most K = 4, the default, so that
# the LA work holds 28 rows (4 x 6 image rows and 4 encoder rows; the CTC
# needs 27). The host builds keep the general ones. A robot beyond them is
# refused by lindy_model_init (LINDY_ERR_CAPACITY), a window beyond them by
# lindy_obs_init (LINDY_ERR_ARG).
# The trajectory planner's capacities fit the thesis circle (three planes) and
# smaller paths (one square, six waypoints): its union of plans is the one
# capacity the cycle state points to that the Quattro does not fix; a spec
# beyond them is refused by lindy_traj_init. The cycle keeps the ROI
# predictions of three cycles, enough for a frame one cycle late (the host's
# four allow two).
PORT_CAPS     := -DLINDY_MAX_COMP=12 -DLINDY_OBS_MAX_WINDOW=4 -DLINDY_LA_MAX_ROWS=28 \
                 -DLINDY_TRAJ_CIRCLE_MAX_PLANES=3 -DLINDY_TRAJ_SQUARE_MAX_PLANES=1 -DLINDY_TRAJ_MAX_CORNERS=6 \
                 -DLINDY_TRAJ_MAX_WAYPOINTS=6 -DLINDY_CYCLE_REQ_RING=3
# The objects depend on the flags that size the core's structs: $(PB)/caps.txt
# holds them and changes when they do, so that no object keeps an old layout.
PORT_CAPS_FILE := $(PB)/caps.txt
ifeq ($(filter clean,$(MAKECMDGOALS)),)
PORT_FLAGS_ID := $(PORT_CAPS) $(PORT_OPT) $(PORT_HOT_SRCS) $(PORT_COLD_SRCS) $(foreach t,$(PORT_TARGETS),$(PORT_OPT_HOT_$(t)))
$(shell mkdir -p $(PB) && echo '$(PORT_FLAGS_ID)' | cmp -s - $(PORT_CAPS_FILE) || echo '$(PORT_FLAGS_ID)' > $(PORT_CAPS_FILE))
endif
PORT_SRCS     := tests/port/startup.c tests/port/port_target.c tests/port/port_fw.c
PORT_TEST_SRCS := tests/port/port_cases.c tests/port/target_main.c
# 16 KiB for both backends, well above what the images use. The Eigen shim's
# runtime-sized temporaries go on the stack (la_eigen_config.h); the largest
# is one reflector column of at most LINDY_LA_MAX_ROWS + LINDY_LA_MAX_COLS
# reals (40 at the firmware capacities), and the painted high-water mark of
# the whole test program is 4.3 KiB on the M7 and 3.1 KiB on the M4F.
PORT_STACK_ref   := 0x4000
PORT_STACK_eigen := 0x4000
PORT_HOST_PREC_d :=
PORT_HOST_PREC_f := -DLINDY_REAL_FLOAT

# Host reference objects: scalar code (no vectorisation), no FMA contraction.
define port_host_rules
$(PB)/host/$(1)/%.o: %.c $(PORT_CAPS_FILE) | deps
	@mkdir -p $$(@D)
	$(CC) -std=c11 $(CWARN) $(FPFLAGS) $(PORT_HOST_OPT) $(PORT_HOST_PREC_$(1)) $(PORT_CAPS) $(PORT_INC) -MMD -MP -c $$< -o $$@
$(PB)/host/$(1)/%.o: %.cpp $(PORT_CAPS_FILE) | deps
	@mkdir -p $$(@D)
	$(CXX) $(CXXCORE) $(CXXWARN) $(FPFLAGS) $(PORT_HOST_OPT) $(PORT_HOST_PREC_$(1)) $(PORT_CAPS) $(CORE_INC) $(EIGEN_FLAGS) -MMD -MP -c $$< -o $$@
$(PB)/host/$(1)/gen/%.o: $(PB)/gen/%.c
	@mkdir -p $$(@D)
	$(CC) -std=c11 $(CWARN) $(PORT_HOST_OPT) $(PORT_INC) -MMD -MP -c $$< -o $$@
endef
$(foreach p,d f,$(eval $(call port_host_rules,$(p))))
port_host_objs = $(patsubst %.c,$(PB)/host/$(1)/%.o,$(CORE_SRCS)) \
                 $(if $(filter eigen,$(2)),$(PB)/host/$(1)/core/la/la_eigen.o,$(PB)/host/$(1)/core/la/la_ref.o)

# Inputs: the firmware's cycle stepped on the host along a lockstep run, with
# the windows it requests rendered by the plant's camera (tests/port/gen_inputs.c).
$(PB)/host/inputs/%.o: tests/port/%.c | deps
	@mkdir -p $(@D)
	$(CC) -std=c11 $(CWARN) $(FPFLAGS) -O2 -Icore -Isim -Ihal -Itests/port -MMD -MP -c $< -o $@
# It links the host's own core (general capacities, like the plant library it uses).
PORT_GEN_INPUTS_OBJS := $(PB)/host/inputs/gen_inputs.o $(PB)/host/inputs/port_fw.o
$(PB)/host/gen-inputs: $(PORT_GEN_INPUTS_OBJS) $(LIB_SIM) $(LIB_HAL) $(LIB_CORE)
	$(CXX) -o $@ $(PORT_GEN_INPUTS_OBJS) $(LIB_SIM) $(LIB_HAL) $(LIB_CORE) $(SYS_LIBS)
$(PB)/gen/port_inputs.c: $(PB)/host/gen-inputs
	@mkdir -p $(@D)
	$< $@

# Expected values: the same cases on the host core of the same scalar type and backend, run a
# second time with the libm functions that are not correctly rounded moved by one ulp
# (tests/port/ulp_wrap.c) to measure each case's tolerance.
PORT_ULP_WRAP := $(foreach f,sin cos sincos atan2 acos cbrt,-Wl,--wrap=$(f) -Wl,--wrap=$(f)f)
define port_expected_rules
$(PB)/host/gen-expected-$(1)-$(2): $(addprefix $(PB)/host/$(1)/,$(patsubst %.c,%.o,tests/port/gen_expected.c tests/port/port_fw.c tests/port/port_cases.c tests/port/ulp_wrap.c)) $(PB)/host/$(1)/gen/port_inputs.o $(call port_host_objs,$(1),$(2))
	$(CXX) -o $$@ $$^ $(PORT_ULP_WRAP) -lm
$(PB)/gen/port_expected_$(1)_$(2).c: $(PB)/host/gen-expected-$(1)-$(2)
	$$< $$@
endef
$(foreach p,d f,$(foreach v,$(PORT_VARIANTS),$(eval $(call port_expected_rules,$(p),$(v)))))

# Target objects and images.
define port_target_rules
$(PB)/$(1)/obj/%.o: %.c $(PORT_CAPS_FILE) | deps
	@mkdir -p $$(@D)
	$(ARM_CC) $(PORT_CPU_$(1)) -std=c11 $(CWARN) $(FPFLAGS) $$(call port_level,$(1),$$<) $(PORT_OPT) $(PORT_REAL_$(1)) \
	  $(PORT_CAPS) $(PORT_INC) -DPORT_TARGET_NAME='"$(PORT_NAME_$(1))"' -MMD -MP -c $$< -o $$@
$(PB)/$(1)/obj/%.o: %.cpp $(PORT_CAPS_FILE) | deps
	@mkdir -p $$(@D)
	$(ARM_CXX) $(PORT_CPU_$(1)) $(CXXCORE) $(CXXWARN) -Wno-psabi $(FPFLAGS) $$(call port_level,$(1),$$<) $(PORT_OPT) \
	  $(PORT_REAL_$(1)) $(PORT_CAPS) $(CORE_INC) \
	  $(EIGEN_FLAGS) -MMD -MP -c $$< -o $$@
$(PB)/$(1)/obj/gen/%.o: $(PB)/gen/%.c $(PORT_CAPS_FILE) | deps
	@mkdir -p $$(@D)
	$(ARM_CC) $(PORT_CPU_$(1)) -std=c11 $(CWARN) -Os $(PORT_OPT) $(PORT_REAL_$(1)) $(PORT_CAPS) $(PORT_INC) -c $$< -o $$@
endef
$(foreach t,$(PORT_TARGETS),$(eval $(call port_target_rules,$(t))))
port_tobj = $(patsubst %.c,$(PB)/$(1)/obj/%.o,$(2))
port_core_tobjs = $(call port_tobj,$(1),$(CORE_SRCS)) \
                  $(if $(filter eigen,$(2)),$(PB)/$(1)/obj/core/la/la_eigen.o,$(PB)/$(1)/obj/core/la/la_ref.o)

define port_image_rules
$(PB)/$(1)/$(2)/test.elf: $(call port_tobj,$(1),$(PORT_SRCS) $(PORT_TEST_SRCS)) $(PB)/$(1)/obj/gen/port_inputs.o \
    $(PB)/$(1)/obj/gen/port_expected_$(PORT_PREC_$(1))_$(2).o $(call port_core_tobjs,$(1),$(2))
	@mkdir -p $$(@D)
	$(ARM_CC) $(PORT_CPU_$(1)) $(PORT_LINK) -Wl,--defsym=__stack_size=$(PORT_STACK_$(2)) -Wl,-Map=$$(@:.elf=.map) $$^ -lm -o $$@
$(PB)/$(1)/$(2)/fw.elf: $(call port_tobj,$(1),$(PORT_SRCS) tests/port/fw_main.c) $(call port_core_tobjs,$(1),$(2))
	@mkdir -p $$(@D)
	$(ARM_CC) $(PORT_CPU_$(1)) $(PORT_LINK) -Wl,-Map=$$(@:.elf=.map) $$^ -lm -o $$@
PORT_ELFS += $(PB)/$(1)/$(2)/test.elf $(PB)/$(1)/$(2)/fw.elf
endef
$(foreach t,$(PORT_TARGETS),$(foreach v,$(PORT_VARIANTS),$(eval $(call port_image_rules,$(t),$(v)))))

# Instruction counting: a TCG plugin for Debian's QEMU, which ships none.
$(PB)/libicount.so: tests/port/plugin/icount.c tests/port/plugin/qemu_plugin_min.h
	@mkdir -p $(@D)
	$(CC) -std=c11 $(CWARN) -O2 -shared -fPIC -Itests/port/plugin -o $@ $<

.PHONY: port port-images test-port
port-images: deps $(PORT_ELFS) $(PB)/libicount.so
port: port-images
	@bash tests/port/run_port.sh $(PB) --report
test-port: port-images
	@bash tests/port/run_port.sh $(PB)
include tests/pil/pil.mk
include tests/fuzz/fuzz.mk
