// pdilc_ff.comp: the learned feedforward with its tables as data (linuxcnc_components.hpp).
#include <sstream>

#include "pdilc/base/number_text.hpp"
#include "pdilc/base/text_format.hpp"
#include "pdilc/export/export_c_header.hpp"
#include "pdilc/export/halcompile_text.hpp"
#include "pdilc/export/linuxcnc_components.hpp"
#include "pdilc/export/linuxcnc_names.hpp"
#include "pdilc/export/linuxcnc_table.hpp"

namespace pdilc {
namespace {

using halcompile::doc;

std::string pins(const ExportedController& c) {
  const std::string u = c.position_unit();
  const std::string L = c.feedforward_unit();
  const bool pd = c.position_indexed();
  const std::string m = Stage::axis_name(c.master);
  const int B = linuxcnc::kLoadBlock;
  std::ostringstream os;
  if (pd) {
    os << "pin in float master_cmd \"commanded position of the master axis " << m << " [" << u
       << "] (joint." << c.master
       << ".motor-pos-cmd): the rests are timed by it and the master's table";
    if (c.index == PdilcIndex::commanded) os << " and the slave's";
    os << " are looked up here, minus master-offset\";\n";
    if (c.index == PdilcIndex::measured)
      os << "pin in float master_pos \"measured position of the master axis " << m << " [" << u
         << "] (its feedback, joint." << c.master
         << ".motor-pos-fb): the slave's table is looked up here, minus master-offset\";\n";
    os << "pin in float master_offset \"where the trajectory runs on this machine [" << u
       << "]: the master's machine position minus its position in the tuned trajectory (the work "
          "offset); the lookup and the rests use position - master-offset. Read at each trial's "
          "start\";\n";
  }
  os << "pin in bit enable \""
     << (pd ? "TRUE: run the learned move, sample 0 of the trial in the first period with enable "
              "TRUE; FALSE: both outputs 0, and the next rise starts a new trial"
            : "TRUE: play the table, sample 0 in the first period with enable TRUE; FALSE: both "
              "outputs 0, and the next rise starts a new trial")
     << "\";\n";
  if (pd)
    os << "pin out unsigned sample \"the trial's sample count in this servo period (0 in the "
          "first period with enable TRUE)\";\n"
       << "pin out bit left_start \"TRUE from the sample at which the commanded master left its "
          "start (the rest before is over)\";\n"
       << "pin out bit arrived \"TRUE from the sample at which the commanded master arrived at "
          "its end (the rest after acts)\";\n";
  else
    os << "pin out unsigned sample \"the table sample output in this servo period\";\n";
  for (const ExportedAxis& a : c.axis)
    os << "pin out float out_" << a.name << " \"learned feedforward of axis " << a.name << " [" << L
       << "]\";\n";
  os << "pin out bit period_ok \"TRUE while the servo period is the tuned " << c.servo_period_ns
     << " ns; at any other period both outputs stay 0\";\n"
     << "pin out u32 entries = " << c.table_size
     << " \"entries per axis of the tables; a table file must have exactly these\";\n"
     << "pin out u32 layout = " << linuxcnc_table_layout(c)
     << " \"the table layout compiled in (grid, rests, size); a table file must carry the "
        "same\";\n"
     << "pin out u32 active_buffer \"the buffer (0 or 1) the servo thread plays\";\n"
     << "pin out bit table_pending \"TRUE while a complete table waits in the other buffer: it "
        "becomes the active one at the next trial start\";\n"
     << "pin out u32 tables_swapped \"tables made active since loadrt (0: the zero table)\";\n"
     << "pin in u32 load_seq \"loader handshake: a new value is a command for this servo "
        "period\";\n"
     << "pin in u32 load_cmd \"loader command: 1 begin (drops a pending table), 2 a block, 3 "
        "commit (load-index = the layout)\";\n"
     << "pin in u32 load_index \"first entry of the block (commit: the layout)\";\n"
     << "pin in u32 load_count \"entries in the block, 1 to " << B << "\";\n"
     << "pin in float load_x_##[" << B << "] \"block values of axis x [" << L << "]\";\n"
     << "pin in float load_y_##[" << B << "] \"block values of axis y [" << L << "]\";\n"
     << "pin out u32 load_ack \"the load-seq of the last command handled\";\n"
     << "pin out bit load_ok \"TRUE: the last command was accepted\";\n";
  return os.str();
}

// The loader's commands, handled in the servo thread into the back buffer only.
std::string load_handler(const std::string& N) {
  std::ostringstream os;
  os << "  if (load_seq != load_ack) {\n"
     << "    __sync_synchronize(); /* the block's values were written before load-seq */\n"
     << "    back = ff_buf + (long)(1 - ff_active) * 2 * " << N << "_TABLE_SIZE;\n"
     << "    load_ok = 0;\n"
     << "    if (load_cmd == 1) {\n"
     << "      ff_pending = 0;\n      ff_loaded = 0;\n      load_ok = 1;\n"
     << "    } else if (load_cmd == 2) {\n"
     << "      n = (long)load_count;\n      at = (long)load_index;\n"
     << "      if (!ff_pending && n >= 1 && n <= " << N
     << "_LOAD_BLOCK && at == ff_loaded && n <= " << N << "_TABLE_SIZE - at) {\n"
     << "        for (i = 0; i < n; ++i) {\n"
     << "          back[at + i] = load_x(i);\n"
     << "          back[" << N << "_TABLE_SIZE + at + i] = load_y(i);\n"
     << "        }\n"
     << "        ff_loaded = at + n;\n        load_ok = 1;\n      }\n"
     << "    } else if (load_cmd == 3) {\n"
     << "      if (!ff_pending && ff_loaded == " << N << "_TABLE_SIZE && load_index == " << N
     << "_LAYOUT) {\n"
     << "        ff_pending = 1;\n        load_ok = 1;\n      }\n"
     << "    }\n"
     << "    load_ack = load_seq;\n"
     << "  }\n";
  return os.str();
}

}  // namespace

std::string linuxcnc_ff_comp(const ExportedController& c, const std::string& name) {
  const std::string N = upper_case(name);
  const std::string u = c.position_unit();
  const std::string L = c.feedforward_unit();
  const bool pd = c.position_indexed();
  const std::string m = Stage::axis_name(c.master);
  const std::string ns = std::to_string(c.servo_period_ns);
  const std::string size = pd ? N + "_FF_ENTRIES" : N + "_FF_SAMPLES";
  std::ostringstream os;
  os << halcompile::preamble(c, "HAL component pdilc_ff (halcompile source)")
     << "// Install: halcompile --install " << linuxcnc::kFfComponent
     << ".comp (package linuxcnc-uspace-dev); " << name << ".hal loads it as\n"
     << "//   loadrt " << linuxcnc::kFfComponent << " names=" << linuxcnc::ff_instance(name)
     << " and connects it. The tables are data: two buffers per axis in HAL's shared memory,\n"
     << "// filled between trials by the userspace loader " << linuxcnc::kLoader
     << " from a table file (" << linuxcnc::table_file(name) << ").\n"
     << "component " << linuxcnc::kFfComponent << " \""
     << doc("learned feedforward of the pdilc-tuned controller of stage " + c.stage_name + " (" +
            to_string(c.controller) + ")")
     << "\";\n"
     << "description \""
     << doc(std::string("Outputs the learned feedforward [") + L + "] of both axes, " +
            (pd ? "PDILC's table exactly as pdilc applies it: a trial starts in the period in "
                  "which enable rises (sample 0); the rest before acts by the sample count until "
                  "the commanded master " +
                      m +
                      " leaves its start, the nodes by the master's "
                      "position (the master's table at its commanded position, the slave's at the "
                      "master's " +
                      (c.index == PdilcIndex::commanded ? "commanded" : "measured") +
                      " position, both minus master-offset; " +
                      (c.sample_grid() ? "linear interpolation between the nodes"
                                       : "a zero-order hold per grid cell") +
                      ", clamped at both ends), the rest after by the sample count since the "
                      "commanded master arrived at its end."
                : "one table sample per servo period from the period in which enable rises, "
                  "the last sample held after the end.") +
            " " + c.feedforward_entry() + ". The tables hold only at the servo period " + ns +
            " ns. They are data, not code: two buffers per axis in HAL shared memory; the servo "
            "thread plays the active one and fills the other from the loader's blocks (" +
            std::to_string(linuxcnc::kLoadBlock) +
            " entries per axis per period), and a complete table becomes the active one only "
            "at the next trial start, never during a trial. Until a table is loaded it plays "
            "zeros.")
     << "\";\n"
     << pins(c) << "variable double *ff_buf;\nvariable long ff_loaded;\nvariable int ff_active;\n"
     << "variable int ff_pending;\nvariable unsigned ff_swaps;\nvariable int trial_on;\n";
  if (pd)
    os << "variable long trial_k;\nvariable long trial_k_start;\nvariable long trial_k_end;\n"
       << "variable double ff_offset;\n";
  else
    os << "variable long next_sample;\n";
  os << "option extra_setup yes;\n"
     << "function _ \"" << (pd ? "the next sample of the trial" : "output the next table sample")
     << ": add it to servo-thread after motion-controller and before the pid\";\n"
     << "license \"GPL\";\n"
     << "author \"pdilc export\";\n"
     << ";;\n\n"
     << "#include \"rtapi_math.h\"\n\n"
     << "#define " << N << "_SERVO_PERIOD_NS " << ns << "L\n"
     << "/* um per " << u << ": the PDILC grid is kept in um, as pdilc has it. */\n"
     << "#define " << N << "_UM_PER_UNIT " << exact_c_double(c.um_per_unit, "um_per_unit") << "\n"
     << "#define " << N << "_LOAD_BLOCK " << linuxcnc::kLoadBlock << "L\n"
     << "#define " << N << "_LAYOUT " << linuxcnc_table_layout(c) << "u\n\n"
     << c_feedforward_block(c, name, true) << "\n"
     << "#define " << N << "_TABLE_SIZE ((long)" << size << ")\n\n"
     << "/* Buffer b of axis a (0 = x, 1 = y) is ff_buf[(2 b + a) TABLE_SIZE ...], zero at first. "
        "*/\n"
     << "EXTRA_SETUP() {\n"
     << "  long i;\n"
     << "  ff_buf = hal_malloc(4 * " << N << "_TABLE_SIZE * (long)sizeof(double));\n"
     << "  if (!ff_buf) {\n"
     << "    rtapi_print_msg(RTAPI_MSG_ERR, \"" << linuxcnc::kFfComponent
     << ": %s: no room for 4 x %ld doubles in HAL shared memory\\n\", prefix, " << N
     << "_TABLE_SIZE);\n"
     << "    return -ENOMEM;\n  }\n"
     << "  for (i = 0; i < 4 * " << N << "_TABLE_SIZE; ++i) ff_buf[i] = 0.0;\n"
     << "  (void)extra_arg;\n  return 0;\n}\n\n"
     << "FUNCTION(_) {\n"
     << "  long i, n, at;\n  double *back;\n  const double *tab_x, *tab_y;\n";
  if (pd) os << "  struct " << name << "_ff_trial t;\n  double x_cmd;\n";
  os << load_handler(N) << "  entries = (unsigned)" << N << "_TABLE_SIZE;\n"
     << "  layout = " << N << "_LAYOUT;\n"
     << "  period_ok = period == " << N << "_SERVO_PERIOD_NS;\n"
     << "  if (!enable || !period_ok) {\n"
     << "    out_x = 0.0;\n    out_y = 0.0;\n    sample = 0;\n    trial_on = 0;\n";
  if (pd) os << "    left_start = 0;\n    arrived = 0;\n";
  os << "  } else {\n"
     << "    if (!trial_on) {\n"
     << "      /* The first period of a trial: a table loaded for it becomes the active one. */\n"
     << "      if (ff_pending) {\n"
     << "        ff_active = 1 - ff_active;\n        ff_pending = 0;\n        ++ff_swaps;\n"
     << "      }\n";
  if (pd)
    os << "      ff_offset = master_offset;\n"
       << "      " << name << "_ff_trial_begin(&t);\n";
  else
    os << "      next_sample = 0;\n";
  os << "      trial_on = 1;\n";
  if (pd)
    os << "    } else {\n"
       << "      t.k = trial_k;\n      t.k_start = trial_k_start;\n      t.k_end = trial_k_end;\n";
  os << "    }\n"
     << "    tab_x = ff_buf + (long)ff_active * 2 * " << N << "_TABLE_SIZE;\n"
     << "    tab_y = tab_x + " << N << "_TABLE_SIZE;\n";
  if (pd) {
    os << "    x_cmd = master_cmd - ff_offset;\n"
       << "    " << name << "_ff_trial_step(&t, x_cmd);\n";
    for (const ExportedAxis& a : c.axis)
      os << "    out_" << a.name << " = " << name << "_ff_value(tab_" << a.name
         << ", t.k, t.k_start, t.k_end, "
         << (c.at_commanded(a) ? "x_cmd" : "master_pos - ff_offset") << ");\n";
    os << "    trial_k = t.k;\n    trial_k_start = t.k_start;\n    trial_k_end = t.k_end;\n"
       << "    sample = t.k > 2147483647L ? 2147483647u : (unsigned)t.k;\n"
       << "    left_start = t.k_start >= 0;\n"
       << "    arrived = t.k_end >= 0;\n";
  } else {
    os << "    i = (long)" << name << "_ff_index(next_sample);\n"
       << "    sample = (unsigned)i;\n"
       << "    out_x = tab_x[i];\n    out_y = tab_y[i];\n"
       << "    if (next_sample < " << N << "_TABLE_SIZE) ++next_sample; /* then held */\n";
  }
  os << "  }\n"
     << "  table_pending = ff_pending;\n"
     << "  active_buffer = (unsigned)ff_active;\n"
     << "  tables_swapped = ff_swaps;\n"
     << "}\n";
  return os.str();
}

}  // namespace pdilc
