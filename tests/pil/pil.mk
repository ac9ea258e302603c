#---------------------------------------------------------------- processor in the loop (README "Processor in the loop")
# make pil        the Cortex-M7 PIL image build/pil/cortex-m7/pil.elf, its icount window markers
#                 (pil.markers, read by lindy-ctl --pil) and the TCG plugin
# make test-pil   tests/tools/pil_test.sh (part of make test)
# The image is built like the port images (Makefile, "embedded port"): the same compiler, CPU,
# options, capacities and no-heap link, and the same core objects.
PIL_B      := $(B)/pil/cortex-m7
PIL_SRCS   := tests/pil/pil_main.c tests/pil/pil_chan.c tools/pil/pil_wire.c tests/port/startup.c tests/port/port_target.c
PIL_OBJS   := $(patsubst %.c,$(PIL_B)/obj/%.o,$(PIL_SRCS))
PIL_ELF    := $(PIL_B)/pil.elf
PIL_MARKERS := $(PIL_B)/pil.markers
# 16 KiB of stack like the port images (their painted high-water mark is 4.3 KiB); the
# message buffers are static.
PIL_STACK  := 0x4000

$(PIL_B)/obj/%.o: %.c | deps
	@mkdir -p $(@D)
	$(ARM_CC) $(PORT_CPU_m7) -std=c11 $(CWARN) $(FPFLAGS) $(PORT_OPT) $(PORT_CAPS) $(PORT_INC) -Itools/pil -Itests/pil \
	  -MMD -MP -c $< -o $@
$(PIL_ELF): $(PIL_OBJS) $(call port_core_tobjs,m7,ref)
	@mkdir -p $(@D)
	$(ARM_CC) $(PORT_CPU_m7) $(PORT_LINK) -Wl,--defsym=__stack_size=$(PIL_STACK) -Wl,-Map=$(@:.elf=.map) $^ -lm -o $@
# The plugin's window is lindy_cycle_step alone: from port_icount_start to port_icount_stop.
$(PIL_MARKERS): $(PIL_ELF)
	@arm-none-eabi-nm $< | awk '$$3=="port_icount_start"{s=$$1} $$3=="port_icount_stop"{e=$$1} \
	  END{if(s==""||e==""){exit 1}; printf "start=0x%s,stop=0x%s\n", s, e}' > $@.tmp && mv $@.tmp $@

-include $(shell find $(B)/pil -name '*.d' 2>/dev/null)

# The wire protocol's unit test on the host (the target decodes with the same code), plain and
# under ASan/UBSan, with the host objects of the rest of the build.
PIL_WIRE_TEST_SRCS := tests/pil/test_pil_wire.c tools/pil/pil_wire.c
define pil_wire_test_rules
$(B)/test/$(1)/pil/test_pil_wire: $(call obj,$(1),$(PIL_WIRE_TEST_SRCS)) $(call core_objs,$(1)) $(call laref_objs,$(1))
	@mkdir -p $$(@D)
	$(CXX) $(LDX_$(1)) -o $$@ $$^ -lcmocka -lm
PIL_TEST_BINS += $(B)/test/$(1)/pil/test_pil_wire
endef
$(foreach v,rel asan,$(eval $(call pil_wire_test_rules,$(v))))

.PHONY: pil test-pil
pil: $(PIL_ELF) $(PIL_MARKERS) $(PB)/libicount.so
	@arm-none-eabi-size $(PIL_ELF)
test-pil: pil $(PIL_TEST_BINS) $(B)/bin/lindy-run $(B)/bin/lindy-ctl $(B)/bin/lindy-plant $(B)/lib/liballoc_count.so
	@bash tests/tools/pil_test.sh $(PIL_TEST_BINS)
