# stride — the one GNU Makefile.
#
#   make            build everything into $(BUILDDIR) (default build/)
#   make ROBOT=path/to/robot.urdf DRIVES=path/to/drives.txt   ... for that robot (README)
#   make test       install packages if missing, build, run every test (unit, SIL, cross)
#   make demo       install packages if missing, walk the circle, draw the pictures
#   make deps       install the Debian 12 packages the project needs (no-op when present)
#   make plots      draw the pattern generator's pictures (PNG, gnuplot)
#   make demo-plan  the circle through walkplan, its pictures, and where they are
#   make bench      benchmarks (cost per tick, typical and worst; latency, real-time factors, stack)
#   make robustness the robustness benchmark: pushes, model error, imperfections, gaits (README)
#   make cross-mcu  the portable core for a Cortex-M4F and a Cortex-M7 (arm-none-eabi), with their sizes
#   make CROSS_COMPILE=aarch64-linux-gnu-   walkctl and the unit tests for a 64-bit ARM board
#   make sanitize   unit and integration suites, walksim, walkctl under ASan + UBSan + LSan
#   make analyze    cppcheck over the code we own
#   make compile_commands.json   every compile command, for editors and clang tools (clangd)
#   make clean      remove $(BUILDDIR) (only it: build/ stays when BUILDDIR points elsewhere)
#   make fuzz       every fuzz target under libFuzzer, 10 million runs each (tests/fuzz/README.md)
#   make soak       a 30-minute in-process walk on random operator commands (SOAK_SEED=, SOAK_MIN=)
#
# Sources are found by folder: firmware/core (the portable core), hal (the CAN and time
# contracts; their backends in hal/linux and hal/mem), firmware/linux (walkctl's Linux parts),
# firmware/util (the programs' shared helpers), sil/sim (the simulator), tests/support
# (test-only code), one folder per program.

CROSS_COMPILE ?=
ifeq ($(origin CC),default)
CC := $(CROSS_COMPILE)gcc
endif
ifeq ($(origin AR),default)
AR := $(CROSS_COMPILE)ar
endif
ifeq ($(CROSS_COMPILE),)
BUILDDIR ?= build
PKG_CONFIG ?= pkg-config
else
BUILDDIR ?= build/$(patsubst %-,%,$(CROSS_COMPILE))
PKG_CONFIG ?= $(CROSS_COMPILE)pkg-config
endif
B := $(BUILDDIR)
comma := ,

CFLAGS ?= -O2 -g
WARN := -std=c99 -Wall -Wextra -Werror -pedantic -Wconversion -Wsign-conversion \
        -Wdouble-promotion -Wfloat-equal -Wundef -Wcast-align -Wswitch-enum \
        -Wmissing-prototypes -Wstrict-prototypes
# Generated LCM code is not ours to make warning-clean.
WARN_GEN := -std=c99 -w
# Each layer sees only the headers of the layers it may use (firmware/DESIGN.md, section 1):
# the core its own folder and the HAL's portable contracts (hal/: hal_can.h is the frame type the
# codecs use; check-core-heap allows no other header from outside firmware/core); the HAL's
# backends (hal/linux: SocketCAN and the POSIX clock, hal/mem: the in-memory bus) the contracts;
# the rest of firmware/ (firmware/linux, the programs walkctl and walkplan) the core, the HAL and
# the LCM types; the unit tests the core and the HAL; sil/ and the other tests everything.
# $(call inc,SOURCE) picks a source's.
INC_CORE  := -Ifirmware/core -Ihal
INC_HAL   := -Ihal -Ihal/linux -Ihal/mem
INC_LINUX := -Ifirmware/core $(INC_HAL) -Ifirmware/linux -Ifirmware/util -I$(B)/lcmgen/c
INC_UNIT  := -Ifirmware/core $(INC_HAL)
INC_SIL   := $(INC_LINUX) -Isil/sim
inc = $(if $(filter firmware/core/%,$(1)),$(INC_CORE),$(if $(filter hal/%,$(1)),$(INC_HAL),$(if \
  $(filter firmware/%,$(1)),$(INC_LINUX),$(if $(filter tests/unit/%,$(1)),$(INC_UNIT),$(INC_SIL)))))
DEPFLAGS = -MMD -MP

CHECK_LIBS := $(shell $(PKG_CONFIG) --libs check 2>/dev/null || echo -lcheck -lsubunit -lrt -lm -pthread)
ODE_CFLAGS := $(shell $(PKG_CONFIG) --cflags ode 2>/dev/null)
ODE_LIBS := $(shell $(PKG_CONFIG) --libs ode 2>/dev/null || echo -lode)
LCM_LIBS := $(shell $(PKG_CONFIG) --libs lcm 2>/dev/null || echo -llcm)
CCD_LIBS := $(shell $(PKG_CONFIG) --libs ccd 2>/dev/null || echo -lccd)
# libsodium: the HMAC-SHA256 of signed commands (firmware/linux/tlm_auth.c)
SODIUM_LIBS := $(shell $(PKG_CONFIG) --libs libsodium 2>/dev/null || echo -lsodium)

# Cross builds for a Debian arch (aarch64-linux-gnu- -> arm64): Check comes from the arm64
# -dev packages (make deps); Debian's liblcm-dev is not multi-arch co-installable, so walkctl
# links against liblcm's and libsodium's arm64 .debs (and what liblcm1 needs) unpacked into a sysroot inside the
# build dir with apt-get download + dpkg-deb -x. Its headers come first via -isystem.
CROSS_DEB_ARCH := $(if $(filter aarch64-linux-gnu-,$(CROSS_COMPILE)),arm64)
ifneq ($(CROSS_DEB_ARCH),)
CROSS_TRIPLET := $(patsubst %-,%,$(CROSS_COMPILE))
LCM_SYSROOT := $(B)/sysroot
LCM_SYSROOT_DEBS := liblcm1 liblcm-dev libglib2.0-0 libffi8 libpcre2-8-0 libmount1 libblkid1 \
  libselinux1 zlib1g libsodium23 libsodium-dev
# the stamp names the list: a sysroot unpacked from another list is made again
LCM_SYSROOT_STAMP := $(LCM_SYSROOT)/.stamp-$(shell echo $(LCM_SYSROOT_DEBS) | cksum | cut -d' ' -f1)
SODIUM_LIBS := -lsodium
LCM_LIBS := -L$(LCM_SYSROOT)/usr/lib/$(CROSS_TRIPLET) \
  -Wl,-rpath-link,$(LCM_SYSROOT)/usr/lib/$(CROSS_TRIPLET) \
  -Wl,-rpath-link,$(LCM_SYSROOT)/lib/$(CROSS_TRIPLET) -llcm
override CFLAGS += -isystem $(LCM_SYSROOT)/usr/include
endif

# ---- the robot -----------------------------------------------------------------------------
# The robot table (robot.h) is generated from the robot's URDF and its drive map by the host tool
# robotgen (firmware/robotgen, libxml2; firmware/DESIGN.md section 2) into $(ROBOT_TABLE), which
# is compiled into the core like its other sources. $(ROBOT_CFG) holds the two paths: it is
# rewritten when they change, so another ROBOT or DRIVES regenerates the table.
ROBOT ?= firmware/robots/paper/robot.urdf
DRIVES ?= firmware/robots/paper/drives.txt
ROBOT_TABLE := $(B)/gen/robot_table.c
ROBOT_CFG := $(B)/gen/robot.cfg
ROBOTGEN := $(B)/host/robotgen
ROBOTGEN_SRC := $(wildcard firmware/robotgen/*.c)
# robotgen runs on the build machine, also in a cross build: the host's compiler and libxml2.
HOST_CC ?= $(if $(CROSS_COMPILE),gcc,$(CC))
HOST_CFLAGS ?= -O2 -g
XML_CFLAGS := $(patsubst -I%,-isystem %,$(shell pkg-config --cflags libxml-2.0 2>/dev/null || echo -I/usr/include/libxml2))
XML_LIBS := $(shell pkg-config --libs libxml-2.0 2>/dev/null || echo -lxml2)
ROBOT_CFG_NOW := $(abspath $(ROBOT)) $(abspath $(DRIVES))
ifneq ($(filter-out clean,$(or $(MAKECMDGOALS),all)),)
$(shell mkdir -p $(B)/gen && { [ "$$(cat $(ROBOT_CFG) 2>/dev/null)" = "$(ROBOT_CFG_NOW)" ] || \
  echo "$(ROBOT_CFG_NOW)" > $(ROBOT_CFG); })
endif
$(ROBOT_CFG):
	@mkdir -p $(@D) && echo "$(ROBOT_CFG_NOW)" > $@
# The second robot (firmware/robots/biped35, README): a walksim of the same objects linked with
# its own generated table, in $(ROBOT2_B) (tests/sil/test_robot2.sh walks it). Built by `all`
# on the host: robotgen, one table and a link, about 2 s.
ROBOT2_DIR := firmware/robots/biped35
ROBOT2_B := $(B)/robot2

# ---- sources -------------------------------------------------------------------------------
CORE_SRC  := $(wildcard firmware/core/*.c)
HAL_SRC   := $(wildcard hal/*.c hal/linux/*.c hal/mem/*.c)
LINUX_SRC := $(wildcard firmware/linux/*.c)
SIM_SRC   := $(wildcard sil/sim/*.c)
LCM_DEFS  := $(wildcard lcmtypes/*.lcm)
# firmware/util: helpers the programs share (checked number parsers, a command line's step file
# or scenario), C99 and its library only; its archive links into every program that uses it.
UTIL_SRC  := $(wildcard firmware/util/*.c)
UTIL_LIB  := $(B)/libstride_util.a
# tests/support: code only the tests and benchmarks use (fakedrv_answer.h, tlm_bench.h), kept out
# of the shipped libraries; its archive links into tests/integ and tests/bench.
TEST_SUPPORT_SRC := $(wildcard tests/support/*.c)
TEST_SUPPORT_LIB := $(B)/libstride_test_support.a
# walkctl but its main(): options, buses, loops, results; an archive for tests/integ to drive.
WALKCTL_LIB := $(B)/libstride_walkctl.a

obj = $(patsubst %.c,$(B)/obj/%.o,$(1))

CORE_LIB  := $(B)/libstride_core.a
HAL_LIB   := $(B)/libstride_hal.a
LINUX_LIB := $(B)/libstride_linux.a
SIM_LIB   := $(B)/libstride_sim.a
LCM_LIB   := $(B)/libstride_lcmtypes.a
LCM_JAR   := $(B)/stride_lcmtypes.jar

# lcmtypes/NAME.lcm holds "package stride; struct NAME" -> stride_NAME.c / .h
LCM_GEN_C := $(patsubst lcmtypes/%.lcm,$(B)/lcmgen/c/stride_%.c,$(LCM_DEFS))
LCM_STAMP := $(B)/lcmgen/c/.stamp

UNIT_TESTS  := $(patsubst tests/unit/%.c,$(B)/tests/%,$(wildcard tests/unit/test_*.c))
INTEG_TESTS := $(patsubst tests/integ/%.c,$(B)/tests/%,$(wildcard tests/integ/test_*.c))
SIL_TESTS   := $(sort $(wildcard tests/*/test_*.sh))
# tests/vcan: Check suites that need real (v)CAN sockets; tests/sil/test_vcan_suites.sh runs them
# through sil/run (native vcan, or inside the VM on a kernel without CAN).
VCAN_TESTS  := $(patsubst tests/vcan/%.c,$(B)/tests/vcan/%,$(wildcard tests/vcan/test_*.c))
# tests/sil/test_vcan_suites.sh is listed only when there are vcan suites for it to run.
ifeq ($(VCAN_TESTS),)
SIL_TESTS   := $(filter-out tests/sil/test_vcan_suites.sh,$(SIL_TESTS))
endif
BENCHES     := $(patsubst tests/bench/%.c,$(B)/bench/%,$(wildcard tests/bench/bench_*.c))
SOAK        := $(B)/tests/soak

PROGRAMS := $(B)/walkplan
ifeq ($(CROSS_COMPILE),)
PROGRAMS += $(B)/walkctl $(B)/walksim $(B)/log2csv $(B)/lcmpub
HOST_ALL := $(LCM_JAR)
HOST_ALL += $(ROBOT2_B)/walksim
else
PROGRAMS += $(B)/walkctl
endif

.PHONY: all test fresh-test demo deps deps-check plots bench robustness cross-mcu cross-aarch64 sanitize analyze clean check-core-heap spy unit unit-build
all: $(PROGRAMS) $(HOST_ALL) $(UNIT_TESTS) $(if $(CROSS_COMPILE),,$(INTEG_TESTS) $(VCAN_TESTS) $(BENCHES) $(SOAK))

# ---- compile -------------------------------------------------------------------------------
# The flags of each compile rule, also written into compile_commands.json (cc_flags: a source's).
CC_FLAGS = $(call inc,$(1)) $(WARN) $(CFLAGS) $(DEPFLAGS)
CC_FLAGS_SIL = $(call inc,$(1)) $(ODE_CFLAGS) $(WARN) $(CFLAGS) $(DEPFLAGS)
CC_FLAGS_GEN = -I$(B)/lcmgen/c $(WARN_GEN) $(CFLAGS)
cc_flags = $(if $(filter $(B)/lcmgen/%,$(1)),$(CC_FLAGS_GEN),$(if $(filter sil/%,$(1)),$(CC_FLAGS_SIL),$(CC_FLAGS)))

# The core's objects also get their frame sizes (-fstack-usage: NAME.su) and call graphs
# (-fcallgraph-info=su: NAME.ci) beside them, for ctrl_tick's worst stack depth
# (tests/bench/stack_depth.py; make bench, tests/sil/test_stack_budget.sh). Code is unchanged.
CORE_STACK_FLAGS := -fstack-usage -fcallgraph-info=su
# The core's loops are short with fixed counts (3-vectors, 6 joints a leg, 13 links): unrolled,
# a walking tick runs about 3k fewer instructions (make bench) with the same results bit for
# bit; the core's text grows from 97 to 128 kB on x86-64. cross-mcu keeps -Os.
CORE_OPT_FLAGS ?= -funroll-loops
$(B)/obj/firmware/core/%.o: firmware/core/%.c
	@mkdir -p $(@D)
	$(CC) $(call cc_flags,$<) $(CORE_OPT_FLAGS) $(CORE_STACK_FLAGS) -c $< -o $@

# the generated robot table: a core source
$(B)/obj/gen/robot_table.o: $(ROBOT_TABLE)
	@mkdir -p $(@D)
	$(CC) $(INC_CORE) $(WARN) $(CFLAGS) $(DEPFLAGS) $(CORE_STACK_FLAGS) -c $< -o $@

$(ROBOT_TABLE): $(ROBOTGEN) $(ROBOT) $(DRIVES) $(ROBOT_CFG)
	@mkdir -p $(@D)
	$(ROBOTGEN) --robot $(ROBOT) --drives $(DRIVES) -o $@
# a ROBOT or DRIVES that does not exist: said plainly (an existing one is a source, up to date)
$(sort $(ROBOT) $(DRIVES)):
	@echo "make: ROBOT=$(ROBOT) DRIVES=$(DRIVES): $@ does not exist" >&2; exit 2

# robotgen: its sources, the core's bus load model (busload.c) and the walking posture from the
# geometry (posture.c and the forward kinematics it uses), built for the host
$(B)/obj/host/%.o: %.c
	@mkdir -p $(@D)
	$(HOST_CC) $(INC_CORE) $(XML_CFLAGS) $(WARN) $(HOST_CFLAGS) $(DEPFLAGS) -c $< -o $@
$(ROBOTGEN): $(patsubst %.c,$(B)/obj/host/%.o,$(ROBOTGEN_SRC) firmware/core/busload.c \
  $(addprefix firmware/core/,posture.c kin_com.c kin_fk.c kin_vec.c))
	@mkdir -p $(@D)
	$(HOST_CC) $(HOST_CFLAGS) -o $@ $^ $(XML_LIBS) -lm

# the second robot's table, core library and walksim (the robot is what robot_table() returns, so
# nothing else is compiled again)
$(ROBOT2_B)/gen/robot_table.c: $(ROBOTGEN) $(ROBOT2_DIR)/robot.urdf $(ROBOT2_DIR)/drives.txt
	@mkdir -p $(@D)
	$(ROBOTGEN) --robot $(ROBOT2_DIR)/robot.urdf --drives $(ROBOT2_DIR)/drives.txt -o $@
$(ROBOT2_B)/obj/robot_table.o: $(ROBOT2_B)/gen/robot_table.c
	@mkdir -p $(@D)
	$(CC) $(INC_CORE) $(WARN) $(CFLAGS) -c $< -o $@
$(ROBOT2_B)/libstride_core.a: $(call obj,$(CORE_SRC)) $(ROBOT2_B)/obj/robot_table.o
	@mkdir -p $(@D)
	rm -f $@
	$(AR) rcs $@ $^
$(ROBOT2_B)/walksim: $(call obj,$(wildcard sil/walksim/*.c)) $(SIM_LIB) $(UTIL_LIB) $(LINUX_LIB) \
  $(ROBOT2_B)/libstride_core.a $(HAL_LIB) $(LCM_LIB)
	$(call link,$(SIM_SYS_LIBS))

$(B)/obj/sil/%.o: sil/%.c $(LCM_STAMP)
	@mkdir -p $(@D)
	$(CC) $(call cc_flags,$<) -c $< -o $@

$(B)/obj/%.o: %.c $(if $(LCM_DEFS),$(LCM_STAMP))
	@mkdir -p $(@D)
	$(CC) $(call cc_flags,$<) -c $< -o $@

$(B)/obj/lcmgen/%.o: $(B)/lcmgen/c/%.c $(LCM_STAMP)
	@mkdir -p $(@D)
	$(CC) $(CC_FLAGS_GEN) -c $< -o $@

$(CORE_LIB): $(call obj,$(CORE_SRC)) $(B)/obj/gen/robot_table.o
$(HAL_LIB): $(call obj,$(HAL_SRC))
$(LINUX_LIB): $(call obj,$(LINUX_SRC))
$(SIM_LIB): $(call obj,$(SIM_SRC))
$(LCM_LIB): $(patsubst $(B)/lcmgen/c/%.c,$(B)/obj/lcmgen/%.o,$(LCM_GEN_C))
$(UTIL_LIB): $(call obj,$(UTIL_SRC))
$(TEST_SUPPORT_LIB): $(call obj,$(TEST_SUPPORT_SRC))
$(WALKCTL_LIB): $(call obj,$(filter-out firmware/walkctl/main.c,$(wildcard firmware/walkctl/*.c)))
$(UTIL_LIB) $(TEST_SUPPORT_LIB) $(WALKCTL_LIB):
	@mkdir -p $(@D)
	rm -f $@
	$(AR) rcs $@ $^
$(CORE_LIB) $(HAL_LIB) $(LINUX_LIB) $(SIM_LIB) $(LCM_LIB):
	@mkdir -p $(@D)
	rm -f $@
	$(AR) rcs $@ $^

# ---- LCM types -----------------------------------------------------------------------------
$(LCM_STAMP): $(LCM_DEFS)
	@mkdir -p $(@D)
	$(if $(LCM_DEFS),lcm-gen -c --c-cpath $(@D) --c-hpath $(@D) $(LCM_DEFS))
	@touch $@
$(LCM_GEN_C): $(LCM_STAMP)
ifneq ($(CROSS_DEB_ARCH),)
# Every object waits for the cross sysroot (they all wait for the LCM stamp).
$(LCM_STAMP): | $(LCM_SYSROOT_STAMP)
$(LCM_SYSROOT_STAMP):
	@rm -rf $(LCM_SYSROOT) && mkdir -p $(LCM_SYSROOT)/debs
	cd $(LCM_SYSROOT)/debs && { apt-get download $(addsuffix :$(CROSS_DEB_ARCH),$(LCM_SYSROOT_DEBS)) || \
	  { $(SUDO) apt-get update -q && apt-get download $(addsuffix :$(CROSS_DEB_ARCH),$(LCM_SYSROOT_DEBS)); }; }
	for d in $(LCM_SYSROOT)/debs/*.deb; do dpkg-deb -x "$$d" $(LCM_SYSROOT) || exit 1; done
	@touch $@
endif

$(LCM_JAR): $(LCM_DEFS)
	@rm -rf $(B)/lcmgen/java && mkdir -p $(B)/lcmgen/java/classes
	lcm-gen -j --jpath $(B)/lcmgen/java $(LCM_DEFS)
	javac -nowarn -cp /usr/share/java/lcm.jar -d $(B)/lcmgen/java/classes $$(find $(B)/lcmgen/java -name '*.java')
	jar cf $@ -C $(B)/lcmgen/java/classes .

# ---- programs ------------------------------------------------------------------------------
# $(call link,SYSTEM_LIBS): link the target from its objects and our libraries ($^, in the order
# listed) with the system libraries after them. Every program, test and benchmark links with it.
define link
@mkdir -p $(@D)
$(CC) $(CFLAGS) -o $@ $^ $(1)
endef
# What links the simulator (walksim, tests/integ, tests/bench): our libraries, then the system's.
SIM_LINK_LIBS := $(SIM_LIB) $(UTIL_LIB) $(LINUX_LIB) $(CORE_LIB) $(HAL_LIB) $(LCM_LIB)
SIM_SYS_LIBS = $(ODE_LIBS) $(CCD_LIBS) $(LCM_LIBS) $(SODIUM_LIBS) -lpthread -lm

$(B)/walkplan: $(call obj,$(wildcard firmware/walkplan/*.c)) $(UTIL_LIB) $(CORE_LIB)
	$(call link,-lm)

$(B)/walkctl: $(call obj,firmware/walkctl/main.c) $(WALKCTL_LIB) $(UTIL_LIB) $(LINUX_LIB) $(CORE_LIB) $(HAL_LIB) $(LCM_LIB)
	$(call link,$(LCM_LIBS) $(SODIUM_LIBS) -lpthread -lm)

$(B)/walksim: $(call obj,$(wildcard sil/walksim/*.c)) $(SIM_LINK_LIBS)
	$(call link,$(SIM_SYS_LIBS))

$(B)/log2csv: $(call obj,$(wildcard sil/log2csv/*.c)) $(LCM_LIB)
	$(call link,$(LCM_LIBS) -lm)

# lcmpub: every stride LCM type with known values (lcm-spy and log2csv tests); signed commands
# (firmware/linux/tlm_auth.c).
$(B)/lcmpub: $(call obj,$(wildcard sil/lcmpub/*.c)) $(UTIL_LIB) $(LINUX_LIB) $(CORE_LIB) $(LCM_LIB)
	$(call link,$(LCM_LIBS) $(SODIUM_LIBS) -lm)

# ---- fuzzing -------------------------------------------------------------------------------
#   make fuzz [FUZZ_RUNS=N] [FUZZ_TIME=S]   every tests/fuzz/fuzz_NAME.c under libFuzzer
# The targets and what they check: tests/fuzz/README.md. Built with clang (libFuzzer, ASan, UBSan)
# into $(B)/fuzz/ with their own objects, so the gcc build is untouched. Each run starts from the
# seeds in tests/fuzz/corpus/NAME and grows $(B)/fuzz/corpus/NAME; a finding is written to
# $(B)/fuzz/crash-NAME-* and stops the run. tests/sil/test_fuzz.sh runs each briefly in make test.
FUZZ_CC := clang
FUZZ_SAN := -fsanitize=address,undefined -fno-sanitize-recover=undefined
FUZZ_FLAGS := -std=c99 -g -O1 -Wall -Wextra -Werror -Wconversion -Wsign-conversion $(FUZZ_SAN)
FUZZ_RUNS ?= 10000000
FUZZ_TIME ?= 0
FUZZ_NAMES := $(patsubst tests/fuzz/fuzz_%.c,%,$(wildcard tests/fuzz/fuzz_*.c))
FUZZ_BINS := $(addprefix $(B)/fuzz/fuzz_,$(FUZZ_NAMES))
# What the targets take from outside the core: the world-file parser, walkctl's options (and
# the telemetry their --lcm-rate check uses), walksim's options and --push parser, log2csv's
# reader, the LCM types. An archive: each target links what
# it uses.
FUZZ_LIB_SRC := $(CORE_SRC) $(ROBOT_TABLE) sil/sim/sim_worldfile.c firmware/walkctl/opts.c $(LINUX_SRC) $(UTIL_SRC) \
  sil/walksim/walksim_opts.c sil/walksim/walksim_push.c sil/log2csv/lcmlog.c
FUZZ_LIB_OBJ := $(patsubst %.c,$(B)/fuzz/obj/%.o,$(FUZZ_LIB_SRC)) \
  $(patsubst $(B)/lcmgen/c/%.c,$(B)/fuzz/obj/lcmgen/%.o,$(LCM_GEN_C))
$(B)/fuzz/obj/%.o: %.c
	@mkdir -p $(@D)
	$(FUZZ_CC) $(INC_SIL) $(FUZZ_FLAGS) -fsanitize=fuzzer-no-link -MMD -MP -c $< -o $@
$(B)/fuzz/obj/lcmgen/%.o: $(B)/lcmgen/c/%.c $(LCM_STAMP)
	@mkdir -p $(@D)
	$(FUZZ_CC) -I$(B)/lcmgen/c -std=c99 -w -g -O1 $(FUZZ_SAN) -fsanitize=fuzzer-no-link -c $< -o $@
$(B)/fuzz/obj/tests/fuzz/%.o: tests/fuzz/%.c $(LCM_STAMP)
	@mkdir -p $(@D)
	$(FUZZ_CC) $(INC_SIL) -Itests/fuzz -Ifirmware/walkctl -Isil/walksim -Isil/log2csv $(FUZZ_FLAGS) -fsanitize=fuzzer-no-link -MMD -MP -c $< -o $@
$(B)/fuzz/libfuzzed.a: $(FUZZ_LIB_OBJ)
	rm -f $@ && $(AR) rcs $@ $^
$(B)/fuzz/fuzz_%: $(B)/fuzz/obj/tests/fuzz/fuzz_%.o $(B)/fuzz/libfuzzed.a
	$(FUZZ_CC) $(FUZZ_SAN) -fsanitize=fuzzer -o $@ $^ $(LCM_LIBS) $(SODIUM_LIBS) -lpthread -lm
.PRECIOUS: $(B)/fuzz/obj/tests/fuzz/%.o
.PHONY: fuzz fuzz-build
fuzz-build: $(FUZZ_BINS)
fuzz: fuzz-build
	@for n in $(FUZZ_NAMES); do \
	  mkdir -p $(B)/fuzz/corpus/$$n; \
	  echo "fuzz $$n: $(FUZZ_RUNS) runs$(if $(filter-out 0,$(FUZZ_TIME)), or $(FUZZ_TIME) s)"; \
	  $(B)/fuzz/fuzz_$$n -runs=$(FUZZ_RUNS) -max_total_time=$(FUZZ_TIME) -print_final_stats=1 \
	    -artifact_prefix=$(B)/fuzz/crash-$$n- $(B)/fuzz/corpus/$$n tests/fuzz/corpus/$$n || exit 1; \
	done
-include $(patsubst %.o,%.d,$(FUZZ_LIB_OBJ) $(patsubst tests/fuzz/%.c,$(B)/fuzz/obj/tests/fuzz/%.o,$(wildcard tests/fuzz/fuzz_*.c)))

# ---- sanitisers ----------------------------------------------------------------------------
#   make sanitize   the unit and integration suites, walksim and walkctl under ASan + UBSan + LSan
# Built by gcc with SAN_FLAGS into $(SAN_B) (a build dir of its own: its own objects, libraries
# and generated LCM code; the normal build is untouched). Every suite runs through tests/run
# (Check's fork mode as in make test), then walksim walks the circle in process and the straight
# walk with tests/sanitize/imperfect.wf (every kind of imperfection on), and walkctl runs 2 s on
# its loopback with telemetry and commands on LCM's in-process memq:// (its threads, the
# telemetry ring, the publishers; no network, no SCHED_FIFO). Everything they print
# goes to $(SAN_B)/sanitize.log; any sanitiser report in it ("==PID==ERROR: ..." of ASan and
# LSan, "FILE:LINE:COL: runtime error: ..." of UBSan, which ignores log_path beside ASan) fails
# the target, and so does a suite or walk that failed. Leak checking is on, with no suppression:
# nothing leaks, ours or the libraries' (ODE, Check, LCM, glib) on these paths.
SAN_B := $(B)/san
SAN_FLAGS := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
SAN_CFLAGS := -O1 -g $(SAN_FLAGS)
SAN_WORLD := tests/sanitize/imperfect.wf
SAN_LOG := $(SAN_B)/sanitize.log
SAN_REPORT_RE := ^==[0-9]+==ERROR: |: runtime error: 
SAN_ENV := ASAN_OPTIONS=detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
SAN_TESTS := $(patsubst $(B)/%,$(SAN_B)/%,$(UNIT_TESTS) $(INTEG_TESTS))
.PHONY: sanitize sanitize-build
sanitize-build: $(UNIT_TESTS) $(INTEG_TESTS) $(B)/walksim $(B)/walkctl
sanitize:
	@[ -z "$(CROSS_COMPILE)" ] || { echo "sanitize: a native build only (CROSS_COMPILE is set)" >&2; exit 1; }
	$(MAKE) --no-print-directory BUILDDIR=$(SAN_B) CFLAGS='$(SAN_CFLAGS)' sanitize-build
	@{ $(SAN_ENV) tests/run $(SAN_TESTS) || echo "sanitize: FAILED: a suite under the sanitisers"; \
	  echo "=== walksim --inproc --scenario circle (sanitised)"; \
	  $(SAN_ENV) $(SAN_B)/walksim --inproc --scenario circle --quiet || echo "sanitize: FAILED: the circle"; \
	  echo "=== walksim --inproc --scenario straight --world $(SAN_WORLD) (sanitised)"; \
	  $(SAN_ENV) $(SAN_B)/walksim --inproc --scenario straight --world $(SAN_WORLD) --quiet || \
	    echo "sanitize: FAILED: the straight walk with $(SAN_WORLD)"; \
	  echo "=== walkctl --loopback --scenario straight --duration 2 --lcm memq:// --commands --insecure-commands (sanitised)"; \
	  $(SAN_ENV) $(SAN_B)/walkctl --loopback --scenario straight --duration 2 --prio 0 --quiet \
	    --lcm memq:// --commands --insecure-commands || echo "sanitize: FAILED: walkctl on its loopback"; } 2>&1 | tee $(SAN_LOG); \
	n=$$(grep -cE '$(SAN_REPORT_RE)' $(SAN_LOG)); \
	if [ "$$n" -ne 0 ]; then grep -E '$(SAN_REPORT_RE)' $(SAN_LOG) >&2; \
	  echo "sanitize: FAIL: $$n sanitiser reports (above; all of it in $(SAN_LOG))" >&2; exit 1; fi; \
	if grep -q '^sanitize: FAILED: ' $(SAN_LOG); then \
	  echo "sanitize: FAIL: $$(grep -c '^sanitize: FAILED: ' $(SAN_LOG)) of the runs failed ($(SAN_LOG))" >&2; exit 1; fi; \
	echo "sanitize: $(words $(SAN_TESTS)) suites, 2 walksim walks and a walkctl run under $(SAN_FLAGS): no reports"

# ---- static analysis ----------------------------------------------------------------------
#   make analyze    cppcheck over the code we own (firmware/, hal/, sil/, tests/)
# Every C file there, with the headers they include (our own and the generated LCM types', whose
# findings are not ours: suppressed by path); system headers are not read. Warnings, style,
# performance and portability; any finding fails the target. Suppressions: inline ones
# (/* cppcheck-suppress ID ; reason */) and tests/analyze/cppcheck.supp, each with its reason.
ANALYZE_DIRS := firmware hal sil tests
CPPCHECK_FLAGS := --std=c99 --enable=warning,style,performance,portability --error-exitcode=1 \
  --inline-suppr --suppressions-list=tests/analyze/cppcheck.supp --suppress='*:$(B)/*' -q -j2 \
  --template='{file}:{line}:{column}: {severity}: {id}: {message}' \
  $(INC_SIL) -Ifirmware/walkctl -Itests/unit -Itests/fuzz
.PHONY: analyze
analyze: $(LCM_STAMP)
	cppcheck $(CPPCHECK_FLAGS) $(ANALYZE_DIRS)
	@echo "analyze: cppcheck $$(cppcheck --version | sed 's/^Cppcheck //'): no findings in $(ANALYZE_DIRS)" \
	  "($$(find $(ANALYZE_DIRS) -name '*.c' | wc -l) C files)"

# ---- LCM tools -----------------------------------------------------------------------------
#   make spy [LCM_URL=udpm://...]   lcm-spy with our types (Debian's /usr/bin/lcm-spy fails on Java 17)
#   make plots-log LOG=run.lcmlog   pictures from a SIL log into $(B)/plots-log/
SPY_CP := /usr/share/java/lcm.jar:/usr/share/java/jchart2d.jar:$(LCM_JAR)
spy: $(LCM_JAR)
	java -Djava.net.preferIPv4Stack=true -cp $(SPY_CP) lcm.spy.Spy $(if $(LCM_URL),--lcm-url=$(LCM_URL))

.PHONY: plots-log
plots: plots-log
plots-log: $(B)/log2csv
	@if [ -z "$(LOG)" ]; then echo "plots-log: no LOG=FILE.lcmlog given: no log pictures drawn"; \
	else sil/log2csv/plot_log.sh $(B)/log2csv "$(LOG)" $(B)/plots-log; fi

# ---- the pattern generator's pictures (gnuplot, pngcairo) -----------------------------------
#   make plots       also draws Figures 4, 5 and 7 of the paper from walkplan into $(B)/plots/
#   make demo-plan   the circle through walkplan and its pictures (prints where the PNGs are)
PLOT_DIR := $(B)/plots
WP_PLOT := $(B)/walkplan -q
.PHONY: plots-plan demo-plan
plots: plots-plan
plots-plan: $(B)/walkplan
	@mkdir -p $(PLOT_DIR)
	$(WP_PLOT) --steps firmware/walkplan/fig4.steps -o $(PLOT_DIR)/fig4.csv --footholds $(PLOT_DIR)/fig4_feet.csv --axes $(PLOT_DIR)/fig4_axes.csv
	$(B)/walkplan --scenario circle -o $(PLOT_DIR)/circle.csv --footholds $(PLOT_DIR)/circle_feet.csv
	awk -F, 'NR > 1 && $$13 != p { print $$1; p = $$13 }' $(PLOT_DIR)/fig4.csv > $(PLOT_DIR)/fig4_bounds.csv
	awk -F, 'NR > 1 && $$13 != p { print $$1; p = $$13 }' $(PLOT_DIR)/circle.csv > $(PLOT_DIR)/circle_bounds.csv
	gnuplot -e "csv='$(PLOT_DIR)/fig4.csv'; feet='$(PLOT_DIR)/fig4_feet.csv'; axes='$(PLOT_DIR)/fig4_axes.csv'; out='$(PLOT_DIR)/fig4_top_view.png'" firmware/walkplan/fig4.gp
	gnuplot -e "csv='$(PLOT_DIR)/fig4.csv'; bounds='$(PLOT_DIR)/fig4_bounds.csv'; out='$(PLOT_DIR)/fig5_xy_time.png'" firmware/walkplan/fig5.gp
	gnuplot -e "csv='$(PLOT_DIR)/circle.csv'; bounds='$(PLOT_DIR)/circle_bounds.csv'; out='$(PLOT_DIR)/fig5_circle_xy_time.png'" firmware/walkplan/fig5.gp
	gnuplot -e "csv='$(PLOT_DIR)/circle.csv'; feet='$(PLOT_DIR)/circle_feet.csv'; out='$(PLOT_DIR)/fig7_circle.png'" firmware/walkplan/fig7.gp
	for g in stairs slope; do $(WP_PLOT) --scenario $$g --rate 200 -o $(PLOT_DIR)/$$g.csv --side $(PLOT_DIR)/$${g}_side.csv && \
	  gnuplot -e "csv='$(PLOT_DIR)/$$g.csv'; side='$(PLOT_DIR)/$${g}_side.csv'; ground='$$g'; out='$(PLOT_DIR)/$${g}_side_view.png'" firmware/walkplan/side.gp || exit 1; done
	@echo "plots: $(PLOT_DIR)/fig4_top_view.png $(PLOT_DIR)/fig5_xy_time.png $(PLOT_DIR)/fig5_circle_xy_time.png $(PLOT_DIR)/fig7_circle.png $(PLOT_DIR)/stairs_side_view.png $(PLOT_DIR)/slope_side_view.png"
demo-plan: plots-plan
	@echo "demo-plan: the circle walked by the pattern generator: $(PLOT_DIR)/fig7_circle.png"
	@echo "demo-plan: its motion against time: $(PLOT_DIR)/fig5_circle_xy_time.png"
	@echo "demo-plan: Figures 4 and 5 of the paper (seven steps): $(PLOT_DIR)/fig4_top_view.png $(PLOT_DIR)/fig5_xy_time.png"

# make demo: the paper's walk on a circle by the simulated robot, over vcan (natively, or in the
# qemu VM where the kernel has no CAN), walkctl and walksim as two processes; then the pictures:
# Figure 10 (pelvis path and footprints), Figure 9 (robot snapshots), and the pattern's own
# Figures 4, 5 and 7.
DEMO_DIR := $(B)/demo
.PHONY: demo
demo: deps
	$(MAKE) all vm
	BUILDDIR=$(B) sil/run circle --pictures --results $(abspath $(DEMO_DIR))
	gnuplot -e "traj='$(DEMO_DIR)/traj.csv'; out='$(DEMO_DIR)/fig10_circle_top_view.png'" sil/walksim/fig10.gp
	gnuplot -e "snap='$(DEMO_DIR)/robot.snap'; traj='$(DEMO_DIR)/traj.csv'; out='$(DEMO_DIR)/fig9_snapshots.png'" sil/walksim/fig9.gp
	$(MAKE) --no-print-directory plots-plan
	@echo
	@echo "demo: the circle walked by the simulated robot: $$(cat $(DEMO_DIR)/summary.txt)"
	@echo "demo: results $(DEMO_DIR)/sim.json (simulator) and $(DEMO_DIR)/ctl.json (controller)"
	@echo "demo: pelvis path and footprints (paper Fig. 10): $(DEMO_DIR)/fig10_circle_top_view.png"
	@echo "demo: robot snapshots (paper Fig. 9): $(DEMO_DIR)/fig9_snapshots.png"
	@echo "demo: the pattern generator's circle (paper Fig. 7): $(PLOT_DIR)/fig7_circle.png"
	@echo "demo: its motion against time (paper Fig. 5): $(PLOT_DIR)/fig5_circle_xy_time.png"

# The simulator's pictures: the circle walked in process by the controller tick on the ODE robot
# (walksim --inproc), its trajectory CSV and robot snapshots, drawn as the paper's Figure 9.
#   make demo-sim    prints where the PNG is;  make bench-sim  (also part of make bench)
SIM_DEMO_DIR := $(B)/demo
.PHONY: demo-sim bench-sim
demo-sim: $(B)/walksim
	@mkdir -p $(SIM_DEMO_DIR)
	-$(B)/walksim --inproc --scenario circle --results $(SIM_DEMO_DIR)/circle.json \
	  --traj $(SIM_DEMO_DIR)/circle.csv --snap $(SIM_DEMO_DIR)/circle.snap
	gnuplot -e "snap='$(SIM_DEMO_DIR)/circle.snap'; traj='$(SIM_DEMO_DIR)/circle.csv'; out='$(SIM_DEMO_DIR)/fig9.png'" sil/walksim/fig9.gp
	@echo "demo-sim: the circle walked on the simulated robot (Figure 9): $(SIM_DEMO_DIR)/fig9.png"
# The terrain scenarios walked in process: side view over the ground and Figure 9's snapshots
# over the stairs / ramp (sil/walksim/terrain.gp).   make demo-terrain  prints where the PNGs are
.PHONY: demo-terrain
demo-terrain: $(B)/walksim
	@mkdir -p $(SIM_DEMO_DIR)
	@for s in stairs slope; do \
	  $(B)/walksim --inproc --scenario $$s --quiet --results $(SIM_DEMO_DIR)/$$s.json --traj $(SIM_DEMO_DIR)/$$s.csv \
	    --snap $(SIM_DEMO_DIR)/$$s.snap --profile $(SIM_DEMO_DIR)/$$s.ground; \
	  gnuplot -e "traj='$(SIM_DEMO_DIR)/$$s.csv'; snap='$(SIM_DEMO_DIR)/$$s.snap'; ground='$(SIM_DEMO_DIR)/$$s.ground'; side='$(SIM_DEMO_DIR)/$${s}_side.png'; view='$(SIM_DEMO_DIR)/$${s}_fig9.png'; name='$$s'" sil/walksim/terrain.gp; \
	  echo "demo-terrain: $$s: $(SIM_DEMO_DIR)/$${s}_side.png $(SIM_DEMO_DIR)/$${s}_fig9.png"; \
	done
bench: bench-sim
bench-sim: $(B)/bench/bench_sim
	$(B)/bench/bench_sim circle

# make robustness: many in-process walks (pushes, model error, imperfect sensors, drives and CAN,
# the gait across its envelope) side by side through GNU parallel, then the report in
# $(B)/robustness/ (tables, robustness.json, PNGs). ROBUST_ARGS passes options to
# tests/robustness/robustness.sh, e.g. ROBUST_ARGS="--compare old.json" or
# ROBUST_ARGS="--sshlogin :,8/user@host" (README). make test runs its smoke version.
.PHONY: robustness
robustness: deps
	$(MAKE) --no-print-directory $(B)/walksim
	BUILDDIR=$(B) tests/robustness/robustness.sh --walksim $(B)/walksim --out $(B)/robustness $(ROBUST_ARGS)

# make envelope: every corner of the gait envelope in process (24 walks, about 45 s), one PASS or
# FAIL line each (README "The gait envelope"); make test walks the corners that pass today.
.PHONY: envelope
envelope: $(B)/walksim
	BUILDDIR=$(B) ENVELOPE_CORNERS=all bash tests/sil/test_sil_envelope.sh

# make terrain: the stairs and slope scenarios with their acceptance, in process and the stairs
# over vcan (tests/sil/test_sil_terrain.sh with TERRAIN_ACCEPT=1; SIL_TERRAIN_VCAN=0: no vcan).
.PHONY: terrain
terrain: all vm
	BUILDDIR=$(B) TERRAIN_ACCEPT=1 bash tests/sil/test_sil_terrain.sh

# ---- tests ---------------------------------------------------------------------------------
# tests/unit: core + hal only (also built and run for aarch64 under qemu).
# tests/integ: may use everything (simulator, LCM, ODE).
# Static pattern rules (not implicit ones), so the objects are real targets that make keeps: an
# implicit chain would delete them as intermediates and the next make would compile them again.
$(UNIT_TESTS): $(B)/tests/%: $(B)/obj/tests/unit/%.o $(CORE_LIB) $(HAL_LIB)
	$(call link,$(CHECK_LIBS) -lm)

$(INTEG_TESTS): $(B)/tests/%: $(B)/obj/tests/integ/%.o $(TEST_SUPPORT_LIB) $(WALKCTL_LIB) $(SIM_LINK_LIBS)
	$(call link,$(CHECK_LIBS) $(SIM_SYS_LIBS))

$(VCAN_TESTS): $(B)/tests/vcan/%: $(B)/obj/tests/vcan/%.o $(LINUX_LIB) $(CORE_LIB) $(HAL_LIB)
	$(call link,$(CHECK_LIBS) -lpthread -lm)

$(BENCHES): $(B)/bench/%: $(B)/obj/tests/bench/%.o $(TEST_SUPPORT_LIB) $(SIM_LINK_LIBS)
	$(call link,$(SIM_SYS_LIBS))

# make soak: the in-process robot walks SOAK_MIN minutes of controller time on random valid and
# hostile operator commands with typical imperfections, then checks falls, faults, memory and
# every counter (tests/soak/soak.c). SOAK_SEED replays a run; make test runs a 2-minute one
# (tests/sil/test_soak.sh).
SOAK_SEED ?= 1
SOAK_MIN ?= 30
.PHONY: soak
$(SOAK): $(B)/obj/tests/soak/soak.o $(SIM_LINK_LIBS)
	$(call link,$(SIM_SYS_LIBS))
soak: $(SOAK)
	$(SOAK) --seed $(SOAK_SEED) --minutes $(SOAK_MIN) --world tests/soak/typical.world

# ---- the SIL VM: Debian's kernel + a busybox initramfs with vcan and 9p (sil/run boots it when
# the host kernel has no CAN). VM_KERNEL: the newest installed Debian kernel; its modules must be
# in /lib/modules/<version>. sil/vm/build.sh writes $(B)/vm/vm.env (kernel path) beside the image.
VM_KERNEL ?= $(shell ls /boot/vmlinuz-*-amd64 2>/dev/null | sort -V | tail -n 1)
VM_IMG := $(B)/vm/initramfs.cpio.gz
.PHONY: vm
vm: $(VM_IMG)
$(VM_IMG): sil/vm/build.sh sil/vm/init $(VM_KERNEL)
	sil/vm/build.sh $@ $(VM_KERNEL)

unit: $(UNIT_TESTS)
	tests/run $(UNIT_TESTS)

# Benchmarks (not timed tests): cost per tick in ns and in callgrind instructions, and walkctl's
# monotonic loop (--loopback: in-process stand-in drives) beside cyclictest. tests/bench/bench.sh.
bench: $(BENCHES) $(B)/walkctl cross-mcu
	tests/bench/bench.sh $(B)

# The core must not reference the heap, nor include an OS header, nor a quoted header from
# outside firmware/core other than CORE_QUOTED_OK (the HAL's CAN contract: the frame type the
# codecs use, firmware/DESIGN.md section 1); a quoted name with a / in it is refused too.
CORE_HEADERS_OK := stdint.h stddef.h stdbool.h math.h float.h errno.h string.h limits.h
CORE_QUOTED_OK := hal_can.h
check-core-heap: $(CORE_LIB)
	@if nm -u $(CORE_LIB) | grep -E '\b(malloc|calloc|realloc|free|aligned_alloc|posix_memalign)\b'; then \
	  echo "check-core-heap: the core references a heap function" >&2; exit 1; \
	else echo "check-core-heap: no heap references in $(CORE_LIB)"; fi
	@bad=$$(grep -hoE '^\s*#\s*include\s*<[^>]+>' firmware/core/*.[ch] | sed -E 's/.*<([^>]+)>.*/\1/' | sort -u | \
	  grep -vxF $(addprefix -e ,$(CORE_HEADERS_OK))); \
	if [ -n "$$bad" ]; then echo "check-core-heap: the core includes OS headers: $$bad" >&2; exit 1; \
	else echo "check-core-heap: the core includes only $(CORE_HEADERS_OK)"; fi
	@bad=$$(grep -HE '^\s*#\s*include\s*"' firmware/core/*.[ch] | \
	  sed -E 's/^([^:]+):[^"]*"([^"]*)".*/\1 \2/' | while read -r f h; do \
	    case "$$h" in */*) echo "$$f: \"$$h\"";; *) [ -f "firmware/core/$$h" ] || \
	      case " $(CORE_QUOTED_OK) " in *" $$h "*) ;; *) echo "$$f: \"$$h\"";; esac;; esac; \
	  done); \
	if [ -n "$$bad" ]; then echo "check-core-heap: the core includes headers from outside firmware/core:" $$bad >&2; exit 1; \
	else echo "check-core-heap: the core's quoted includes are its own headers and $(CORE_QUOTED_OK)"; fi

# aarch64: walkctl and the unit tests, built with Debian's cross compiler; the tests run under
# qemu-aarch64 (with CK_FORK=no: Check's fork mode hangs under qemu-user).
AARCH64_B := $(B)/aarch64
cross-aarch64:
	$(MAKE) CROSS_COMPILE=aarch64-linux-gnu- BUILDDIR=$(AARCH64_B) $(AARCH64_B)/walkctl unit-build

unit-build: $(UNIT_TESTS)

# make test: deps, build, sanitize, analyze, tests; it prints (and writes to
# $(B)/stage-times.txt) how long each took. A failed sanitize or analyze does not stop the tests;
# it fails make test at the end.
test:
	@t0=$$(date +%s); \
	$(MAKE) --no-print-directory deps || exit 1; t1=$$(date +%s); \
	{ $(MAKE) all vm && $(MAKE) check-core-heap cross-mcu cross-aarch64; } || exit 1; t2=$$(date +%s); \
	$(MAKE) --no-print-directory sanitize; rs=$$?; t3=$$(date +%s); \
	$(MAKE) --no-print-directory analyze; ra=$$?; t4=$$(date +%s); \
	tests/run $(UNIT_TESTS) $(INTEG_TESTS) \
	  $(addprefix qemu:,$(patsubst $(B)/%,$(AARCH64_B)/%,$(UNIT_TESTS))) \
	  $(SIL_TESTS); rc=$$?; t5=$$(date +%s); \
	mkdir -p $(B); \
	echo "stage times: deps $$((t1 - t0))s, build $$((t2 - t1))s, sanitize $$((t3 - t2))s," \
	  "analyze $$((t4 - t3))s, tests $$((t5 - t4))s" | tee $(B)/stage-times.txt; \
	[ $$rs -eq 0 ] || { echo "test: make sanitize failed (above)"; rc=1; }; \
	[ $$ra -eq 0 ] || { echo "test: make analyze failed (above)"; rc=1; }; \
	exit $$rc

# make fresh-test: make test in a bare Debian 12 root made for the run (mmdebstrap), from a clone
# of this repository's HEAD, as on a user's new machine; removed afterwards. Needs root. CI runs it.
.PHONY: fresh-test
fresh-test:
	tests/fresh/fresh_root.sh test

# ---- Debian packages -----------------------------------------------------------------------
# Everything make demo and make test use, named here (not left to what another package happens to
# pull in), installed with --no-install-recommends; each package's Recommends were read and the
# ones needed are listed: libc6-dev-arm64-cross (of gcc-aarch64-linux-gnu: the cross C library),
# xauth (of xvfb), libnewlib-arm-none-eabi (of gcc-arm-none-eabi); parallel (make robustness)
# recommends nothing; clang (its clang-14 recommends llvm-14-dev and python3: neither needed)
# and libclang-rt-14-dev (libFuzzer and the sanitizer runtimes; recommends nothing) build
# make fuzz; cppcheck (recommends nothing) runs make analyze; gcc's ASan, LSan and UBSan
# runtimes (make sanitize) come with build-essential (gcc-12 depends on them).
# `file` and python3 are used by the script tests; openjdk-17-jre (not only the
# headless JDK) has the AWT's X11 library lcm-spy's window needs; libsodium-dev (signed
# commands) and libxml2-dev (robotgen reads the URDF with it) recommend nothing. CI proves the list
# in a bare Debian 12 root (make fresh-test).
DEB_PKGS := build-essential pkg-config check libode-dev libccd-dev liblcm-dev liblcm-bin \
  liblcm-java libjchart2d-java openjdk-17-jdk-headless openjdk-17-jre gnuplot-nox xvfb xauth \
  imagemagick can-utils iproute2 rt-tests valgrind file python3 qemu-system-x86 qemu-user \
  busybox-static \
  cpio kmod linux-image-amd64 gcc-arm-none-eabi libnewlib-arm-none-eabi gcc-aarch64-linux-gnu \
  libc6-dev-arm64-cross parallel clang libclang-rt-14-dev libsodium-dev cppcheck libxml2-dev
DEB_PKGS_ARM64 := check:arm64 libsubunit-dev:arm64
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
deps:
	@missing=""; for p in $(DEB_PKGS) $(DEB_PKGS_ARM64); do \
	  dpkg-query -W -f='$${db:Status-Status}\n' "$$p" 2>/dev/null | grep -qx installed || missing="$$missing $$p"; \
	done; \
	if [ -z "$$missing" ]; then echo "deps: all Debian packages present"; exit 0; fi; \
	echo "deps: installing$$missing"; \
	case "$$missing" in *:arm64*) dpkg --print-foreign-architectures | grep -qx arm64 || $(SUDO) dpkg --add-architecture arm64;; esac; \
	$(SUDO) apt-get update -q && \
	DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -q --no-install-recommends $$missing
	@$(MAKE) --no-print-directory deps-check

# What the build and the tests use, each with the package that brings it (command, pkg-config
# module or file). Checked after every install, so a package missing from DEB_PKGS is named at
# once rather than found by a failing compile or test. (lcm is checked by its header: its .pc
# wants glib's, which liblcm-dev does not bring; the link falls back to -llcm.)
DEPS_USED := cmd:gcc:build-essential cmd:pkg-config:pkg-config pc:check:check pc:ode:libode-dev \
  pc:ccd:libccd-dev pc:libsodium:libsodium-dev pc:libxml-2.0:libxml2-dev file:/usr/include/lcm/lcm.h:liblcm-dev cmd:lcm-gen:liblcm-bin cmd:lcm-logger:liblcm-bin \
  file:/usr/share/java/lcm.jar:liblcm-java file:/usr/share/java/jchart2d.jar:libjchart2d-java \
  cmd:javac:openjdk-17-jdk-headless \
  file:/usr/lib/jvm/java-17-openjdk-amd64/lib/libawt_xawt.so:openjdk-17-jre \
  cmd:gnuplot:gnuplot-nox cmd:Xvfb:xvfb cmd:xauth:xauth \
  cmd:import:imagemagick cmd:candump:can-utils cmd:ip:iproute2 cmd:cyclictest:rt-tests \
  cmd:valgrind:valgrind cmd:file:file cmd:python3:python3 cmd:parallel:parallel \
  cmd:qemu-system-x86_64:qemu-system-x86 cmd:qemu-aarch64:qemu-user file:/bin/busybox:busybox-static \
  cmd:cpio:cpio cmd:modinfo:kmod glob:/boot/vmlinuz-*-amd64:linux-image-amd64 \
  cmd:arm-none-eabi-gcc:gcc-arm-none-eabi file:/usr/lib/arm-none-eabi/include/stdint.h:libnewlib-arm-none-eabi \
  cmd:aarch64-linux-gnu-gcc:gcc-aarch64-linux-gnu \
  file:/usr/aarch64-linux-gnu/include/stdio.h:libc6-dev-arm64-cross \
  file:/usr/lib/aarch64-linux-gnu/pkgconfig/check.pc:check:arm64 cmd:clang:clang \
  glob:/usr/lib/llvm-14/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a:libclang-rt-14-dev \
  cmd:cppcheck:cppcheck glob:/usr/lib/gcc/x86_64-linux-gnu/*/libasan.so:build-essential \
  glob:/usr/lib/gcc/x86_64-linux-gnu/*/libubsan.so:build-essential
.PHONY: deps-check
deps-check:
	@bad=""; for u in $(DEPS_USED); do \
	  kind=$${u%%:*}; rest=$${u#*:}; what=$${rest%%:*}; pkg=$${rest#*:}; \
	  case $$kind in \
	    cmd) command -v "$$what" >/dev/null ;; \
	    pc) $(PKG_CONFIG) --exists "$$what" ;; \
	    file) [ -e "$$what" ] ;; \
	    glob) ls $$what >/dev/null 2>&1 ;; \
	  esac || bad="$$bad\n  $$what (Debian package $$pkg)"; \
	done; \
	if [ -n "$$bad" ]; then printf "deps: missing after the install:$$bad\nadd the package to DEB_PKGS in the Makefile\n" >&2; exit 1; fi; \
	echo "deps: the $(words $(DEPS_USED)) commands, libraries and files the build and tests use are there"

# ---- Cortex-M4F and Cortex-M7 builds of the core ------------------------------------------------
# The M4F's FPU is single precision (the core's double runs in software there); the M7 with
# fpv5-d16 has a double-precision FPU, the class of MCU that runs this core at speed. Each into
# its own folder (build/mcu, build/mcu-m7), started empty, checked for heap references, sized.
MCU_CC := arm-none-eabi-gcc
MCU_COMMON := -mthumb -mfloat-abi=hard -Os -ffunction-sections -fdata-sections $(CORE_STACK_FLAGS)
MCU_FLAGS := -mcpu=cortex-m4 -mfpu=fpv4-sp-d16 $(MCU_COMMON)
MCU_M7_FLAGS := -mcpu=cortex-m7 -mfpu=fpv5-d16 $(MCU_COMMON)
# $(call mcu_build,folder,flags,name)
define mcu_build
	@mkdir -p $(1) && rm -f $(1)/*.o $(1)/*.su $(1)/*.ci $(1)/*.a
	@for f in $(CORE_SRC) $(ROBOT_TABLE); do \
	  echo "  MCU $(3) $$f"; \
	  $(MCU_CC) $(INC_CORE) $(WARN) $(2) -c $$f -o $(1)/$$(basename $$f .c).o || exit 1; \
	done
	arm-none-eabi-ar rcs $(1)/libstride_core.a $(1)/*.o
	@if arm-none-eabi-nm -u $(1)/libstride_core.a | grep -E '\b(malloc|calloc|realloc|free|_sbrk|_malloc_r|_free_r)\b'; then \
	  echo "cross-mcu: the $(3) core references a heap function" >&2; exit 1; fi
	arm-none-eabi-size -t $(1)/*.o
endef
cross-mcu: $(ROBOT_TABLE)
	$(call mcu_build,$(B)/mcu,$(MCU_FLAGS),Cortex-M4F)
	$(call mcu_build,$(B)/mcu-m7,$(MCU_M7_FLAGS),Cortex-M7)
	@if arm-none-eabi-nm -u $(B)/mcu-m7/libstride_core.a | grep -E '\b__aeabi_d(add|sub|mul|div|cmp[a-z]*)\b'; then \
	  echo "cross-mcu: the Cortex-M7 core calls software double arithmetic (is the FPU flag lost?)" >&2; exit 1; fi
	@printf 'cross-mcu: the core, text + data + bss: Cortex-M4F (fpv4-sp-d16, software double) %s bytes, Cortex-M7 (fpv5-d16, double in hardware) %s bytes\n' \
	  "$$(arm-none-eabi-size -t $(B)/mcu/*.o | awk 'END { print $$4 }')" \
	  "$$(arm-none-eabi-size -t $(B)/mcu-m7/*.o | awk 'END { print $$4 }')"

# compile_commands.json (repository root, where clangd and clang-tidy look): one entry per C file
# we compile, with the exact command of its rule above; rewritten on every call (it is cheap).
CDB_SRC := $(CORE_SRC) $(HAL_SRC) $(LINUX_SRC) $(SIM_SRC) $(UTIL_SRC) \
  $(wildcard $(addsuffix /*.c,firmware/walkplan firmware/walkctl sil/walksim sil/log2csv sil/lcmpub)) \
  $(wildcard tests/unit/test_*.c tests/integ/test_*.c tests/vcan/test_*.c tests/bench/bench_*.c tests/soak/*.c) $(TEST_SUPPORT_SRC)
json_str = "$(subst ",\",$(subst \,\\,$(1)))"
cdb_obj = $(if $(filter $(B)/lcmgen/%,$(1)),$(patsubst $(B)/lcmgen/c/%.c,$(B)/obj/lcmgen/%.o,$(1)),$(call obj,$(1)))
cdb_entry = {"directory": $(call json_str,$(CURDIR)), "file": $(call json_str,$(1)), "output": $(call json_str,$(call cdb_obj,$(1))), "command": $(call json_str,$(CC) $(call cc_flags,$(1)) -c $(1) -o $(call cdb_obj,$(1)))}
.PHONY: compile_commands.json
compile_commands.json: $(LCM_STAMP)
	$(file >$@,[)
	$(foreach f,$(CDB_SRC) $(LCM_GEN_C),$(file >>$@,$(call cdb_entry,$(f))$(if $(filter $(lastword $(CDB_SRC) $(LCM_GEN_C)),$(f)),,$(comma))))
	$(file >>$@,])
	@echo "compile_commands.json: $(words $(CDB_SRC) $(LCM_GEN_C)) compile commands (build dir $(B))"

# make clean removes $(B) and nothing else: with BUILDDIR elsewhere, build/ is left as it is (and
# with CROSS_COMPILE set, only build/<triplet>). It refuses a BUILDDIR that holds the sources.
clean:
	@case "$(abspath $(CURDIR))/" in "$(abspath $(B))"/*) \
	  echo "clean: BUILDDIR=$(B) contains the sources; not removed" >&2; exit 1;; esac
	rm -rf $(B)

-include $(shell find $(B)/obj -name '*.d' 2>/dev/null)
