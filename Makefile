# rcal: the only entry point. Everything is built into build/.
#
#   make                build the firmware library, the host tools and every test
#   make test           every check CI runs (unit tests, the LCM link integration
#                       test, sanitizers, ARM build and symbol checks, static
#                       analysis); what .ci/run calls
#   make integration    rcal-controller, rcal publish and rcal status over real LCM,
#                       kept on this machine: a private network namespace (as root,
#                       or through a user namespace), else tcpq over 127.0.0.1
#   make demo           the main job on built-in examples (tools/demo), about a minute
#   make bench          benchmarks: print figures, never fail on time
#   make fuzz           libFuzzer on the calibration decoder, FUZZ_SECONDS (60) in all
#   make firmware-arm   the Cortex-M4F (float) and Cortex-M7 (double) libraries
#   make m4-check       the firmware's vectors on an emulated Cortex-M4F against the host
#   make install PREFIX=/usr/local
#   make clean
#
# Sources are found by wildcard, so a new firmware/src/*.c, host/src/<stage>/*.cpp or
# tests/*/test_*.c[pp] needs no edit here. host/src has a folder per pipeline stage;
# tools/check-layers (part of make test) keeps each stage to the stages before it.

SHELL := /bin/bash
.SHELLFLAGS := -eu -o pipefail -c
.DEFAULT_GOAL := all
.SUFFIXES:
.DELETE_ON_ERROR:
# Keep intermediate objects (support objects are built by pattern rules).
.SECONDARY:
MAKEFLAGS += --no-builtin-rules
# Build with every core unless the caller chose -j.
ifeq ($(filter -j%,$(MAKEFLAGS)),)
MAKEFLAGS += -j$(shell nproc 2>/dev/null || echo 2)
endif

B := build
PREFIX ?= /usr/local
# V=1 shows every command; by default a short line per step.
ifeq ($(V),1)
say :=
else
say = @printf '  %-6s %s\n' $(1) $(2);
endif

# --- dependencies: install the Debian packages when a check fails ------------
ifeq ($(filter clean,$(MAKECMDGOALS)),)
DEPS_STATUS := $(shell tools/check-deps >/dev/null 2>&1 || tools/bootstrap >&2; \
                       tools/check-deps >/dev/null 2>&1 && echo ok)
ifneq ($(DEPS_STATUS),ok)
$(error rcal: dependencies still missing after tools/bootstrap: $(shell tools/check-deps))
endif
endif

CC := gcc
CXX := g++
ARM_CC := arm-none-eabi-gcc
ARM_AR := arm-none-eabi-ar
ARM_SIZE := arm-none-eabi-size

# --- firmware (C99) ------------------------------------------------------------
FW_SRCS := $(wildcard firmware/src/*.c)
FW_WARN := -std=c99 -pedantic-errors -Wall -Wextra -Werror \
  -Wconversion -Wsign-conversion -Wdouble-promotion -Wfloat-equal -Wshadow -Wundef \
  -Wcast-qual -Wcast-align -Wstrict-prototypes -Wmissing-prototypes -Wmissing-declarations \
  -Wswitch-enum -Wvla -Wwrite-strings -Wpointer-arith -Wold-style-definition \
  -fno-common -ffunction-sections -fdata-sections -ffp-contract=off
FW_STACK := -fstack-usage -fcallgraph-info=su -Wstack-usage=2048
FW_INC := -Ifirmware/include

SAN := -g -O1 -fsanitize=address,undefined,float-divide-by-zero,float-cast-overflow \
  -fno-sanitize-recover=all -fno-omit-frame-pointer
ARM_M4F := -mthumb -mcpu=cortex-m4 -mfpu=fpv4-sp-d16 -mfloat-abi=hard -DRCAL_SINGLE_PRECISION=1
ARM_M7 := -mthumb -mcpu=cortex-m7 -mfpu=fpv5-d16 -mfloat-abi=hard

# Variants of the firmware library: name, compiler, archiver, flags.
FW_VARIANTS := host-double host-float test-double test-float san-double san-float cortex-m4f cortex-m7
FWV_CC_host-double := $(CC)
FWV_CC_host-float := $(CC)
FWV_CC_test-double := $(CC)
FWV_CC_test-float := $(CC)
FWV_CC_san-double := $(CC)
FWV_CC_san-float := $(CC)
FWV_CC_cortex-m4f := $(ARM_CC)
FWV_CC_cortex-m7 := $(ARM_CC)
FWV_FLAGS_host-double := -O2 -g -DNDEBUG $(FW_STACK)
FWV_FLAGS_host-float := -O2 -g -DNDEBUG -DRCAL_SINGLE_PRECISION=1 $(FW_STACK)
FWV_FLAGS_test-double := -O2 -g
FWV_FLAGS_test-float := -O2 -g -DRCAL_SINGLE_PRECISION=1
FWV_FLAGS_san-double := $(SAN)
FWV_FLAGS_san-float := $(SAN) -DRCAL_SINGLE_PRECISION=1
FWV_FLAGS_cortex-m4f := -O2 -DNDEBUG $(ARM_M4F) $(FW_STACK)
FWV_FLAGS_cortex-m7 := -O2 -DNDEBUG $(ARM_M7) $(FW_STACK)
FWV_AR_cortex-m4f := $(ARM_AR)
FWV_AR_cortex-m7 := $(ARM_AR)

# The archives also depend on the list of sources, so deleting a source rebuilds them
# (otherwise its stale member would stay in librcal.a).
FW_SRC_LIST := $(B)/firmware/sources.list
ifneq ($(filter clean,$(MAKECMDGOALS)),clean)
$(shell mkdir -p $(B)/firmware; [ "$$(cat $(FW_SRC_LIST) 2>/dev/null)" = "$(FW_SRCS)" ] || \
        echo "$(FW_SRCS)" > $(FW_SRC_LIST))
endif

define fw_lib
FW_OBJS_$(1) := $$(patsubst firmware/src/%.c,$(B)/firmware/$(1)/obj/%.o,$(FW_SRCS))
$(B)/firmware/$(1)/obj/%.o: firmware/src/%.c
	@mkdir -p $$(@D)
	$$(call say,CC,$$@)$$(FWV_CC_$(1)) $$(FWV_FLAGS_$(1)) $$(FW_WARN) $$(FW_INC) -MMD -MP -c $$< -o $$@
$(B)/firmware/$(1)/librcal.a: $$(FW_OBJS_$(1)) $(FW_SRC_LIST)
	@rm -f $$@
	$$(call say,AR,$$@)$$(or $$(FWV_AR_$(1)),ar) rcs $$@ $$(FW_OBJS_$(1))
-include $$(FW_OBJS_$(1):.o=.d)
endef
$(foreach v,$(FW_VARIANTS),$(eval $(call fw_lib,$(v))))

# --- LCM message types: lcm-gen output, generated at build time, never committed ----
# shared/lcm/rcalmsg/*.lcm -> build/gen/c/rcalmsg_*.{c,h} (C, --c-no-pubsub: LCM's own
# encoder for the firmware tests, the benchmarks and the link probe) and
# build/gen/rcalmsg/*.hpp (C++, for host/src/link/lcm_io.cpp and the host tests).
# Both are included with -isystem: they are third-party code to our warnings.
LCM_TYPES := $(wildcard shared/lcm/rcalmsg/*.lcm)
LCM_GEN_TESTED := lcm-gen 1.3.1
GEN_STAMP := $(B)/gen/lcm-gen.stamp
GEN_C_SRCS := $(patsubst shared/lcm/rcalmsg/%.lcm,$(B)/gen/c/rcalmsg_%.c,$(LCM_TYPES))
$(GEN_STAMP): $(LCM_TYPES) tools/check-lcm
	@tools/check-lcm $(LCM_TYPES)
	@rm -rf $(B)/gen/c $(B)/gen/rcalmsg
	@mkdir -p $(B)/gen/c $(B)/gen/rcalmsg
	@lcm-gen --version > $(B)/gen/lcm-gen.version
	@echo "  LCMGEN $(B)/gen ($$(cat $(B)/gen/lcm-gen.version); tested with $(LCM_GEN_TESTED))"
	@[ "$$(cat $(B)/gen/lcm-gen.version)" = "$(LCM_GEN_TESTED)" ] || \
	  echo "  warning: $$(cat $(B)/gen/lcm-gen.version) differs from $(LCM_GEN_TESTED); the fingerprint tests decide"
	$(if $(filter 1,$(V)),,@)lcm-gen -c --c-no-pubsub --c-cpath $(B)/gen/c --c-hpath $(B)/gen/c $(LCM_TYPES)
	$(if $(filter 1,$(V)),,@)lcm-gen -x --cpp-hpath $(B)/gen $(LCM_TYPES)
	@touch $@
$(GEN_C_SRCS): $(GEN_STAMP) ;
GEN_INC := -isystem $(B)/gen/c
# LCM's lcm_coretypes.h stores doubles through int64_t pointers, which breaks C's
# strict aliasing: gcc -O2 then reads stale values from a just-decoded message
# (seen in host/src/link/lcm_io.cpp). Everything that inlines it gets -fno-strict-aliasing.
LCM_ALIAS := -fno-strict-aliasing
# lcm-gen's C has unused parameters; nothing else is relaxed.
GEN_CFLAGS := -std=c99 -Wall -Wextra -Werror -Wno-unused-parameter -ffunction-sections -fdata-sections -ffp-contract=off \
  $(LCM_ALIAS)

# $(1): firmware variant whose flags (sanitizers, optimisation) the generated C shares
define gen_lib
GEN_OBJS_$(1) := $$(patsubst $(B)/gen/c/%.c,$(B)/gen/$(1)/%.o,$(GEN_C_SRCS))
$(B)/gen/$(1)/%.o: $(B)/gen/c/%.c $(GEN_STAMP)
	@mkdir -p $$(@D)
	$$(call say,CC,$$@)$(CC) $$(FWV_FLAGS_$(1)) $(GEN_CFLAGS) $(GEN_INC) -c $$< -o $$@
$(B)/gen/$(1)/librcalmsg.a: $$(GEN_OBJS_$(1))
	@rm -f $$@
	$$(call say,AR,$$@)ar rcs $$@ $$^
endef
$(foreach v,host-double host-float test-double test-float san-double san-float,$(eval $(call gen_lib,$(v))))

# --- firmware tests: one executable per tests/firmware/test_*.c and variant ------
SUP_SRCS := $(wildcard tests/support/*.c)
FW_TEST_SRCS := $(wildcard tests/firmware/test_*.c)
TEST_CFLAGS := -std=c99 -Wall -Wextra -Werror -Wshadow -Wno-missing-field-initializers -ffp-contract=off
TEST_INC := -Itests/support -Ifirmware/include -Ifirmware/src $(GEN_INC)
ALLOC_WRAP := -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc -Wl,--wrap=free

# $(1): firmware variant the tests link (test-* or san-*)
define fw_tests
SUP_OBJS_$(1) := $$(patsubst tests/support/%.c,$(B)/tests/$(1)/support/%.o,$(SUP_SRCS))
$(B)/tests/$(1)/support/%.o: tests/support/%.c $(GEN_STAMP)
	@mkdir -p $$(@D)
	$$(call say,CC,$$@)$(CC) $$(FWV_FLAGS_$(1)) $$(TEST_CFLAGS) $$(TEST_INC) -MMD -MP -c $$< -o $$@
$(B)/tests/$(1)/firmware/%: tests/firmware/%.c $$(SUP_OBJS_$(1)) $(B)/firmware/$(1)/librcal.a \
    $(B)/gen/$(1)/librcalmsg.a
	@mkdir -p $$(@D)
	$$(call say,LD,$$@)$(CC) $$(FWV_FLAGS_$(1)) $$(TEST_CFLAGS) $$(TEST_INC) -MMD -MP $$< $$(SUP_OBJS_$(1)) \
	  $(B)/firmware/$(1)/librcal.a $(B)/gen/$(1)/librcalmsg.a -lcmocka -lm -lpthread $(ALLOC_WRAP) -o $$@
# The fuzz harness's entry point, replaying tests/data/fuzz/ as a normal test.
$(B)/tests/$(1)/fuzz/test_fuzz_replay: tests/fuzz/test_fuzz_replay.c tests/fuzz/fuzz_params.c \
    $$(SUP_OBJS_$(1)) $(B)/firmware/$(1)/librcal.a $(B)/gen/$(1)/librcalmsg.a
	@mkdir -p $$(@D)
	$$(call say,LD,$$@)$(CC) $$(FWV_FLAGS_$(1)) $$(TEST_CFLAGS) $$(TEST_INC) -Itests/fuzz -MMD -MP $$< \
	  tests/fuzz/fuzz_params.c $$(SUP_OBJS_$(1)) $(B)/firmware/$(1)/librcal.a $(B)/gen/$(1)/librcalmsg.a \
	  -lcmocka -lm -lpthread $(ALLOC_WRAP) -o $$@
FW_TESTS_$(1) := $$(patsubst tests/firmware/%.c,$(B)/tests/$(1)/firmware/%,$(FW_TEST_SRCS)) \
  $(B)/tests/$(1)/fuzz/test_fuzz_replay
-include $$(SUP_OBJS_$(1):.o=.d) $$(addsuffix .d,$$(FW_TESTS_$(1)))
endef
$(foreach v,test-double test-float san-double san-float,$(eval $(call fw_tests,$(v))))

# --- host (C++17): library of host/src, one program per host/app/<name>/ ----------
HOST_SRCS := $(wildcard host/src/*/*.cpp)
HOST_APPS := $(notdir $(wildcard host/app/*))
HOST_TEST_SRCS := $(wildcard tests/host/test_*.cpp)
HOST_WARN := -std=c++17 -Wall -Wextra -Wpedantic -Werror -Wshadow -Wconversion -Wsign-conversion \
  -Wnon-virtual-dtor -Woverloaded-virtual -Wold-style-cast
SYS_INC := -isystem /usr/include/eigen3 -isystem /usr/include/coin -isystem /usr/include/suitesparse \
  $(patsubst -I%,-isystem %,$(shell pkg-config --cflags-only-I lcm glib-2.0 2>/dev/null))
HOST_INC := -Ihost/src -Ifirmware/include -isystem $(B)/gen $(SYS_INC) -DHAVE_CSTDDEF
HOST_LIBS := -lipopt -lspqr -lcholmod -lsuitesparseconfig -lyaml-cpp -ltinyxml2 -lnlopt \
  $(shell pkg-config --libs lcm 2>/dev/null) -lpthread -lm

# The host tests read URDFs with urdfdom too: ROS's own parser, independent of ours.
TEST_HOST_LIBS := -lurdfdom_model

HOSTV_FLAGS_rel := -O2 -g -pthread
HOSTV_FLAGS_san := $(SAN) -pthread
HOSTV_FW_rel := test-double
HOSTV_FW_san := san-double

# $(1): host variant (rel or san)
define host_build
HOST_OBJS_$(1) := $$(patsubst host/src/%.cpp,$(B)/host/$(1)/obj/%.o,$(HOST_SRCS))
$(B)/host/$(1)/obj/%.o: host/src/%.cpp $(GEN_STAMP)
	@mkdir -p $$(@D)
	$$(call say,CXX,$$@)$(CXX) $$(HOSTV_FLAGS_$(1)) $$(HOST_WARN) $$(HOST_INC) $$(OBJ_FLAGS) -MMD -MP -c $$< -o $$@
# The one host file that includes LCM (see LCM_ALIAS).
$(B)/host/$(1)/obj/link/lcm_io.o: OBJ_FLAGS := $(LCM_ALIAS)
$(B)/host/$(1)/librcalhost.a: $$(HOST_OBJS_$(1))
	@rm -f $$@
	$$(call say,AR,$$@)ar rcs $$@ $$^
$(B)/tests/host-$(1)/host/%: tests/host/%.cpp $(B)/host/$(1)/librcalhost.a \
    $(B)/firmware/$$(HOSTV_FW_$(1))/librcal.a $$(SUP_OBJS_$$(HOSTV_FW_$(1))) \
    $(B)/gen/$$(HOSTV_FW_$(1))/librcalmsg.a $(GEN_STAMP)
	@mkdir -p $$(@D)
	$$(call say,LD,$$@)$(CXX) $$(HOSTV_FLAGS_$(1)) $$(HOST_WARN) $$(HOST_INC) -Itests/support $(GEN_INC) $(LCM_ALIAS) -MMD -MP $$< \
	  $$(SUP_OBJS_$$(HOSTV_FW_$(1))) $(B)/host/$(1)/librcalhost.a $(B)/firmware/$$(HOSTV_FW_$(1))/librcal.a \
	  $(B)/gen/$$(HOSTV_FW_$(1))/librcalmsg.a $$(HOST_LIBS) $(TEST_HOST_LIBS) -lcmocka -o $$@
HOST_TESTS_$(1) := $$(patsubst tests/host/%.cpp,$(B)/tests/host-$(1)/host/%,$(HOST_TEST_SRCS))
-include $$(HOST_OBJS_$(1):.o=.d) $$(addsuffix .d,$$(HOST_TESTS_$(1)))
endef
$(foreach v,rel san,$(eval $(call host_build,$(v))))

# $(1): program name (host/app/$(1)/*.cpp -> build/bin/$(1)); host/app/rcal is apart
define host_app
APP_OBJS_$(1) := $$(patsubst host/app/$(1)/%.cpp,$(B)/app/$(1)/%.o,$$(wildcard host/app/$(1)/*.cpp))
$(B)/app/$(1)/%.o: host/app/$(1)/%.cpp $(GEN_STAMP)
	@mkdir -p $$(@D)
	$$(call say,CXX,$$@)$(CXX) $$(HOSTV_FLAGS_rel) $$(HOST_WARN) $$(HOST_INC) -MMD -MP -c $$< -o $$@
$(B)/bin/$(1): $$(APP_OBJS_$(1)) $(B)/host/rel/librcalhost.a $(B)/firmware/host-double/librcal.a
	@mkdir -p $$(@D)
	$$(call say,LD,$$@)$(CXX) $$(HOSTV_FLAGS_rel) $$(APP_OBJS_$(1)) $(B)/host/rel/librcalhost.a \
	  $(B)/firmware/host-double/librcal.a $$(HOST_LIBS) -o $$@
-include $$(APP_OBJS_$(1):.o=.d)
endef
$(foreach a,$(filter-out rcal,$(HOST_APPS)),$(eval $(call host_app,$(a))))

# rcal is three programs (host/app/rcal/commands.def says which links which command):
# rcal itself (no solver, no LCM, so it starts in about a millisecond), rcal-fit (Ipopt, MUMPS, SuiteSparse, NLopt) and rcal-link
# (LCM); rcal runs the other two's commands by exec. main.cpp is each one's main.
RCAL_DEF := host/app/rcal/commands.def
# (\x28 is an opening parenthesis, which make would count.)
RCAL_PROGRAMS := $(sort $(shell sed -n 's/^RCAL_COMMAND\x28[a-z_]*, *\([a-z-]*\),.*/\1/p' $(RCAL_DEF)))
rcal_cmds = $(shell sed -n 's/^RCAL_COMMAND\x28\([a-z_]*\), *$(1),.*/\1/p' $(RCAL_DEF))
# rcal links yaml-cpp from its archive; rcal-fit links Ipopt, MUMPS (sequential),
# SuiteSparse, LAPACK/BLAS and the Fortran and OpenMP runtimes from their archives
# (Debian's -dev packages ship them): loading ~30 shared objects took about 4 ms of
# every fit. tinyxml2 (URDF), METIS, SCOTCH and NLopt have no archive in Debian and
# stay shared, and with tinyxml2 so does libstdc++.
LIBS_rcal := -Wl,--as-needed -l:libyaml-cpp.a -ltinyxml2 -lm
LIBS_rcal-fit := -Wl,--as-needed -Wl,-Bstatic -lipopt -ldmumps_seq -lmumps_common_seq -lmpiseq_seq -lpord_seq \
  -lspqr -lcholmod -lamd -lcolamd -lccolamd -lcamd -lsuitesparseconfig -llapack -lblas -lgfortran -lquadmath \
  -lgomp -lyaml-cpp -Wl,-Bdynamic -ltinyxml2 -lnlopt -l:libmetis.so.5 -l:libesmumps-7.0.so -l:libscotch-7.0.so \
  -l:libscotcherr-7.0.so -lpthread -lm -ldl
LIBS_rcal-link := -Wl,--as-needed $(HOST_LIBS)
$(B)/app/rcal/cmd_%.o: host/app/rcal/cmd_%.cpp $(GEN_STAMP)
	@mkdir -p $(@D)
	$(call say,CXX,$@)$(CXX) $(HOSTV_FLAGS_rel) $(HOST_WARN) $(HOST_INC) -MMD -MP -c $< -o $@
# $(1): program of commands.def
define rcal_program
APP_OBJS_$(1) := $(B)/app/rcal/main-$(1).o $$(patsubst %,$(B)/app/rcal/cmd_%.o,$$(call rcal_cmds,$(1)))
$(B)/app/rcal/main-$(1).o: host/app/rcal/main.cpp $(GEN_STAMP)
	@mkdir -p $$(@D)
	$$(call say,CXX,$$@)$(CXX) $$(HOSTV_FLAGS_rel) $$(HOST_WARN) $$(HOST_INC) -DRCAL_PROGRAM='"$(1)"' -MMD -MP -c $$< -o $$@
$(B)/bin/$(1): $$(APP_OBJS_$(1)) $(B)/host/rel/librcalhost.a $(B)/firmware/host-double/librcal.a
	@mkdir -p $$(@D)
	$$(call say,LD,$$@)$(CXX) $$(HOSTV_FLAGS_rel) $$(APP_OBJS_$(1)) $(B)/host/rel/librcalhost.a \
	  $(B)/firmware/host-double/librcal.a $$(LIBS_$(1)) -o $$@
-include $$(APP_OBJS_$(1):.o=.d)
endef
$(foreach p,$(RCAL_PROGRAMS),$(eval $(call rcal_program,$(p))))
BINS := $(addprefix $(B)/bin/,$(filter-out rcal,$(HOST_APPS)) $(RCAL_PROGRAMS))

# Generated code (LCM) lands in build/gen; nothing generated is committed.
.PHONY: gen
gen: $(GEN_STAMP)

# --- benchmarks -----------------------------------------------------------------
BENCH_C_SRCS := $(wildcard tests/bench/bench_*.c)
# $(1): firmware variant (host-double or host-float)
define bench_c
$(B)/bench/$(1)/%: tests/bench/%.c $(B)/firmware/$(1)/librcal.a $(B)/gen/$(1)/librcalmsg.a
	@mkdir -p $$(@D)
	$$(call say,LD,$$@)$(CC) $$(FWV_FLAGS_$(1)) -std=c99 -Wall -Wextra -Werror -Ifirmware/include -Ifirmware/src -Itests/support \
	  $(GEN_INC) $$< tests/support/rcal_test_models.c tests/support/rcal_test_messages.c \
	  $(B)/firmware/$(1)/librcal.a $(B)/gen/$(1)/librcalmsg.a -lm -o $$@
BENCH_$(1) := $$(patsubst tests/bench/%.c,$(B)/bench/$(1)/%,$(BENCH_C_SRCS))
endef
$(foreach v,host-double host-float,$(eval $(call bench_c,$(v))))
# Host benchmarks (tests/bench/bench_*.cpp) link the host library like a program.
BENCH_CXX_SRCS := $(wildcard tests/bench/bench_*.cpp)
BENCH_host := $(patsubst tests/bench/%.cpp,$(B)/bench/host/%,$(BENCH_CXX_SRCS))
$(B)/bench/host/%: tests/bench/%.cpp $(B)/host/rel/librcalhost.a $(B)/firmware/host-double/librcal.a | gen
	@mkdir -p $(@D)
	$(call say,LD,$@)$(CXX) $(HOSTV_FLAGS_rel) $(HOST_WARN) $(HOST_INC) -Itests/support -MMD -MP $< \
	  $(B)/host/rel/librcalhost.a $(B)/firmware/host-double/librcal.a $(HOST_LIBS) -o $@
-include $(addsuffix .d,$(BENCH_host))

# --- integration test and controller benchmark (tests/integration/) ------------------
# Real processes and real LCM, kept on this machine by tests/integration/local_lcm:
# UDP multicast only inside a private network namespace that it makes and removes (as
# root, or through a user namespace), else LCM's tcpq over 127.0.0.1. rcal-test-link makes, encodes and sends test
# messages (never installed).
LINK_TOOL := $(B)/tests/integration/rcal-test-link
$(LINK_TOOL): tests/integration/rcal_test_link.cpp $(B)/host/rel/librcalhost.a $(B)/firmware/host-double/librcal.a | gen
	@mkdir -p $(@D)
	$(call say,LD,$@)$(CXX) $(HOSTV_FLAGS_rel) $(HOST_WARN) $(HOST_INC) -Itests/support -MMD -MP $< \
	  $(B)/host/rel/librcalhost.a $(B)/firmware/host-double/librcal.a $(HOST_LIBS) -o $@
-include $(LINK_TOOL).d
INTEGRATION := $(BINS) $(LINK_TOOL)
define RUN_INTEGRATION
	@tests/integration/lcm_netns.sh $(B)
endef
.PHONY: integration
integration: $(INTEGRATION)
	$(RUN_INTEGRATION)

# --- Cortex-M4F under emulation (tests/m4/, tools/m4-estimate) ------------------------
# tests/m4/m4_harness.c linked bare-metal against the M4F library and newlib's libm,
# and the same harness on the host float library, which writes the reference vectors.
M4_ELF := $(B)/m4/harness.elf
M4_VECTORS := $(B)/m4/vectors.bin
M4_LIB := $(B)/firmware/cortex-m4f/librcal.a
$(B)/m4/m4_harness.o: tests/m4/m4_harness.c
	@mkdir -p $(@D)
	$(call say,CC,$@)$(ARM_CC) $(FWV_FLAGS_cortex-m4f) $(TEST_CFLAGS) -Wdouble-promotion -ffunction-sections \
	  -fdata-sections $(FW_INC) -MMD -MP -c $< -o $@
$(M4_ELF): $(B)/m4/m4_harness.o tests/m4/m4.ld $(M4_LIB)
	$(call say,LD,$@)$(ARM_CC) $(ARM_M4F) -nostartfiles -T tests/m4/m4.ld -Wl,--gc-sections \
	  -Wl,-Map,$(B)/m4/harness.map $< $(M4_LIB) -lm -o $@
# The correction path alone, linked like the harness: its flash is what `make bench`
# prints against the 16 KiB target.
M4_FLASH_ELF := $(B)/m4/flash-correction.elf
$(M4_FLASH_ELF): tests/m4/flash_correction.c tests/m4/m4.ld $(M4_LIB)
	@mkdir -p $(@D)
	$(call say,LD,$@)$(ARM_CC) $(FWV_FLAGS_cortex-m4f) $(FW_WARN) $(FW_INC) -nostartfiles -T tests/m4/m4.ld \
	  -Wl,--gc-sections -Wl,--entry=harness_flash_correction $< $(M4_LIB) -lm -o $@
$(B)/m4/m4-vectors: tests/m4/m4_vectors.c tests/m4/m4_harness.c tests/m4/m4_harness.h \
    tests/support/rcal_test_models.c tests/support/rcal_test_models.h $(B)/firmware/host-float/librcal.a
	@mkdir -p $(@D)
	$(call say,LD,$@)$(CC) $(filter-out -fstack-usage -Wstack-usage=%,$(FWV_FLAGS_host-float)) $(TEST_CFLAGS) \
	  $(TEST_INC) $(filter %.c,$^) $(B)/firmware/host-float/librcal.a -lm -o $@
$(M4_VECTORS): $(B)/m4/m4-vectors
	$(call say,GEN,$@)$< $@
-include $(B)/m4/m4_harness.d

define RUN_M4_CHECK
	@tools/m4-estimate check $(M4_ELF) $(M4_VECTORS)
endef
.PHONY: m4-check
m4-check: $(M4_ELF) $(M4_VECTORS)
	$(RUN_M4_CHECK)
# make test replays the vectors on the emulated M4F; make bench estimates its cycles.
test bench: $(M4_ELF) $(M4_VECTORS)

# --- fuzzing: libFuzzer harness of decode + verify (tests/fuzz/) -------------------
# `make fuzz` fuzzes the double and the float build for FUZZ_SECONDS in all, from the
# seeds of tests/fuzz/fuzz_seeds.c plus tests/data/fuzz/; `make test` builds the
# harness and replays those inputs once (and test_fuzz_replay replays them with gcc).
FUZZ_SECONDS ?= 60
FUZZ_CFLAGS := -g -O1 -fsanitize=fuzzer,address,undefined,float-divide-by-zero,float-cast-overflow \
  -fno-sanitize-recover=all -fno-omit-frame-pointer -std=c99 -Wall -Wextra -Werror -ffp-contract=off \
  $(FW_INC) -Ifirmware/src -Itests/fuzz
FUZZ_DEPS := tests/fuzz/fuzz_params.c tests/fuzz/fuzz_params.h $(FW_SRCS) $(wildcard firmware/include/rcal/*.h) \
  firmware/src/rcal_internal.h
FUZZERS := $(B)/fuzz/double/fuzz_params $(B)/fuzz/float/fuzz_params
$(B)/fuzz/double/fuzz_params: $(FUZZ_DEPS)
	@mkdir -p $(@D)
	$(call say,CLANG,$@)clang $(FUZZ_CFLAGS) tests/fuzz/fuzz_params.c $(FW_SRCS) -lm -o $@
$(B)/fuzz/float/fuzz_params: $(FUZZ_DEPS)
	@mkdir -p $(@D)
	$(call say,CLANG,$@)clang $(FUZZ_CFLAGS) -DRCAL_SINGLE_PRECISION=1 tests/fuzz/fuzz_params.c $(FW_SRCS) -lm -o $@
$(B)/fuzz/fuzz_seeds: tests/fuzz/fuzz_seeds.c tests/fuzz/fuzz_params.h $(B)/tests/test-double/support/rcal_test_models.o \
    $(B)/tests/test-double/support/rcal_test_messages.o $(B)/firmware/test-double/librcal.a \
    $(B)/gen/test-double/librcalmsg.a
	@mkdir -p $(@D)
	$(call say,LD,$@)$(CC) $(FWV_FLAGS_test-double) $(TEST_CFLAGS) $(TEST_INC) -Itests/fuzz $< \
	  $(filter %.o %.a,$^) -lm -o $@
$(B)/fuzz/seeds.stamp: $(B)/fuzz/fuzz_seeds
	@rm -rf $(B)/fuzz/seeds && mkdir -p $(B)/fuzz/seeds
	@$< $(B)/fuzz/seeds
	@touch $@
define RUN_FUZZ_REPLAY
	@for f in $(FUZZERS); do \
	  $$f -runs=0 tests/data/fuzz $(B)/fuzz/seeds >$(B)/fuzz/replay.log 2>&1 || { cat $(B)/fuzz/replay.log; exit 1; }; \
	  echo "fuzz: ok   $$f replayed $$(sed -n 's/.*seed corpus: files: \([0-9]*\).*/\1/p' $(B)/fuzz/replay.log) inputs of tests/data/fuzz and the seeds"; \
	done
endef

# --- link probe (STYLE C8.4): firmware verify + lcm-gen's _decode, --gc-sections ---
$(B)/symbols/probe-link: tests/symbols/probe_link.c $(B)/firmware/host-double/librcal.a $(B)/gen/host-double/librcalmsg.a
	@mkdir -p $(@D)
	$(call say,LD,$@)$(CC) -O2 -std=c99 -ffunction-sections -fdata-sections -Ifirmware/include $(GEN_INC) $< \
	  $(B)/firmware/host-double/librcal.a $(B)/gen/host-double/librcalmsg.a -Wl,--gc-sections -o $@
# The same probe calling _copy too must fail the check (the checker's negative control).
$(B)/symbols/probe-link-copy: tests/symbols/probe_link.c $(B)/firmware/host-double/librcal.a $(B)/gen/host-double/librcalmsg.a
	@mkdir -p $(@D)
	$(call say,LD,$@)$(CC) -O2 -std=c99 -DPROBE_COPY=1 -ffunction-sections -fdata-sections -Ifirmware/include \
	  $(GEN_INC) $< $(B)/firmware/host-double/librcal.a $(B)/gen/host-double/librcalmsg.a -Wl,--gc-sections -o $@
LINK_PROBES := $(B)/symbols/probe-link $(B)/symbols/probe-link-copy

# --- top-level targets ----------------------------------------------------------
ALL_FW_TESTS := $(FW_TESTS_test-double) $(FW_TESTS_test-float)
SAN_FW_TESTS := $(FW_TESTS_san-double) $(FW_TESTS_san-float)
ALL_HOST_TESTS := $(HOST_TESTS_rel)
SAN_HOST_TESTS := $(HOST_TESTS_san)

.PHONY: all firmware host tests unit sanitize lint layers standalone lcm-check cross firmware-arm symbols fuzz test bench demo install clean compile
all: firmware host tests
firmware: $(B)/firmware/host-double/librcal.a $(B)/firmware/host-float/librcal.a
host: $(BINS)
tests: $(ALL_FW_TESTS) $(ALL_HOST_TESTS)

define RUN_UNIT
	@tools/run-tests unit $(ALL_FW_TESTS) $(ALL_HOST_TESTS)
endef
define RUN_SANITIZE
	@ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
	  tools/run-tests sanitize $(SAN_FW_TESTS) $(SAN_HOST_TESTS)
endef
define RUN_LAYERS
	@tools/check-layers host/src
	@tools/check-layers --self-test
endef
# The repository stands alone: no tracked file names a folder beside the checkout.
define RUN_STANDALONE
	@tools/check-standalone
	@tools/check-standalone --self-test
endef
# The demo's end: its UR10 step runs and prints before/after (tools/demo --steps 3).
define RUN_DEMO_END
	@/usr/bin/python3 tests/integration/demo_end.py --self-test
	@/usr/bin/python3 tests/integration/demo_end.py --build $(B)
endef
define RUN_LINT
	@echo "lint: cppcheck firmware/ tests/"
	@cppcheck --quiet --enable=warning,style,performance,portability --error-exitcode=2 --inline-suppr \
	  --std=c99 --suppress=missingIncludeSystem -DRCAL_SINGLE_PRECISION=0 -DRCAL_MAX_JOINTS=8 \
	  -Ifirmware/include -Ifirmware/src -Itests/support -Itests/fuzz firmware/src tests/firmware tests/support tests/fuzz
	@echo "lint: ok"
endef
define RUN_ARM
	@$(ARM_SIZE) -t $(B)/firmware/cortex-m4f/librcal.a $(B)/firmware/cortex-m7/librcal.a
	@tools/check-symbols --nm arm-none-eabi-nm --single-precision $(B)/firmware/cortex-m4f/librcal.a
	@tools/check-symbols --nm arm-none-eabi-nm $(B)/firmware/cortex-m7/librcal.a
endef
define RUN_SYMBOLS
	@tools/check-symbols --nm nm $(B)/firmware/host-double/librcal.a
	@tools/check-symbols --nm nm $(B)/firmware/host-float/librcal.a
	@tools/check-symbols --no-allocator $(B)/symbols/probe-link
	@if tools/check-symbols --no-allocator $(B)/symbols/probe-link-copy 2>/dev/null; then \
	  echo "symbols: the link probe check accepted a program that calls lcm-gen's _copy"; exit 1; \
	else echo "check-symbols: rejects the link probe that calls _copy, as it must"; fi
	@if tools/check-symbols --nm nm $(B)/symbols/probe-host.a 2>/dev/null || \
	    tools/check-symbols --nm arm-none-eabi-nm --single-precision $(B)/symbols/probe-m4f.a 2>/dev/null; then \
	  echo "symbols: the checker accepted a forbidden probe object"; exit 1; \
	else echo "check-symbols: rejects the forbidden probe objects, as it must"; fi
endef

# Objects the symbol checker must reject (tests/symbols/).
$(B)/symbols/probe-host.a: tests/symbols/probe_forbidden.c
	@mkdir -p $(@D)
	$(call say,CC,$@)$(CC) -O2 -c $< -o $(B)/symbols/probe-host.o && ar rcs $@ $(B)/symbols/probe-host.o
$(B)/symbols/probe-m4f.a: tests/symbols/probe_forbidden.c
	@mkdir -p $(@D)
	$(call say,CC,$@)$(ARM_CC) -O2 $(ARM_M4F) -c $< -o $(B)/symbols/probe-m4f.o && $(ARM_AR) rcs $@ $(B)/symbols/probe-m4f.o
SYMBOL_PROBES := $(B)/symbols/probe-host.a $(B)/symbols/probe-m4f.a

unit: $(ALL_FW_TESTS) $(ALL_HOST_TESTS) $(BINS)
	$(RUN_UNIT)
sanitize: $(SAN_FW_TESTS) $(SAN_HOST_TESTS)
	$(RUN_SANITIZE)
lint:
	$(RUN_LINT)
layers:
	$(RUN_LAYERS)
standalone:
	$(RUN_STANDALONE)
firmware-arm cross: $(B)/firmware/cortex-m4f/librcal.a $(B)/firmware/cortex-m7/librcal.a
	$(RUN_ARM)
symbols: $(B)/firmware/host-double/librcal.a $(B)/firmware/host-float/librcal.a $(SYMBOL_PROBES) $(LINK_PROBES)
	$(RUN_SYMBOLS)
lcm-check:
	@tools/check-lcm $(LCM_TYPES)
fuzz: $(FUZZERS) $(B)/fuzz/seeds.stamp
	@tools/fuzz $(FUZZ_SECONDS) $(B)/fuzz tests/data/fuzz $(FUZZERS)

# Build everything in parallel first, then run the checks one after the other so
# their reports do not interleave.
TEST_BUILD := $(ALL_FW_TESTS) $(ALL_HOST_TESTS) $(SAN_FW_TESTS) $(SAN_HOST_TESTS) $(BINS) $(BENCH_host) \
  $(B)/firmware/cortex-m4f/librcal.a $(B)/firmware/cortex-m7/librcal.a \
  $(B)/firmware/host-double/librcal.a $(B)/firmware/host-float/librcal.a $(SYMBOL_PROBES) $(LINK_PROBES) \
  $(FUZZERS) $(B)/fuzz/seeds.stamp $(INTEGRATION)
# Everything `make test` and `make bench` compile, without running anything.
compile: $(TEST_BUILD) $(BENCH_host-double) $(BENCH_host-float) $(M4_FLASH_ELF)

test: $(TEST_BUILD)
	$(RUN_STANDALONE)
	@tools/check-lcm $(LCM_TYPES)
	$(RUN_LAYERS)
	$(RUN_UNIT)
	$(RUN_INTEGRATION)
	$(RUN_DEMO_END)
	$(RUN_SANITIZE)
	$(RUN_FUZZ_REPLAY)
	$(RUN_ARM)
	$(RUN_M4_CHECK)
	$(RUN_SYMBOLS)
	$(RUN_LINT)
	@echo "make test: all checks passed"

bench: $(BENCH_host-double) $(BENCH_host-float) $(BENCH_host) $(BINS) $(M4_FLASH_ELF) $(B)/firmware/cortex-m4f/librcal.a \
    $(B)/firmware/cortex-m7/librcal.a $(INTEGRATION)
	@tools/bench --arm $(B)/firmware/cortex-m4f --arm $(B)/firmware/cortex-m7 $(BENCH_host-double) \
	  $(BENCH_host-float) $(BENCH_host)
	@tests/integration/controller_bench.sh $(B)
	@tools/m4-estimate bench $(M4_ELF) $(M4_VECTORS) --lib $(M4_LIB) --su $(B)/firmware/cortex-m4f/obj
	@printf 'm4f correction path alone (%s: slot + rcal_correct_joints_tracking, --gc-sections, newlib libm): %s B flash (target 16 KiB = 16384 B)\n' \
	  $(M4_FLASH_ELF) $$($(ARM_SIZE) $(M4_FLASH_ELF) | awk 'NR == 2 { print $$1 + $$2 }')

# The main job on built-in examples (tools/demo): seed5's dime experiment, the four
# solvers, the report, the live LCM link to rcal-controller, the real UR10 data set.
demo: $(BINS)
	@tools/demo | tee $(B)/demo.log
	@/usr/bin/python3 tests/integration/demo_end.py --build $(B) --log $(B)/demo.log

install: $(BINS)
	install -d $(PREFIX)/bin $(PREFIX)/share/rcal
	install -m 755 $(BINS) $(PREFIX)/bin/
	install -m 644 tools/report.py $(PREFIX)/share/rcal/report.py

clean:
	rm -rf $(B)
