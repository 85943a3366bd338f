#include "pdilc/export/linuxcnc_loader.hpp"

#include "pdilc/export/export_header_text.hpp"
#include "pdilc/export/linuxcnc_names.hpp"

namespace pdilc {
namespace {

// @MAGIC@ and @BLOCK@ are filled in.
const char* const kSource =
    R"C(/* pdilc_ff_load: the userspace loader of pdilc_ff's tables (written by pdilc export).
 *
 *   loadusr -w pdilc_ff_load INSTANCE FILE      e.g. loadusr -w pdilc_ff_load tuned-ff tuned.table
 *
 * Build: halcompile --compile --userspace pdilc_ff_load.c (or --install, root).
 * The servo thread never reads a file: this program reads FILE, checks all of it (format,
 * layout, entry count, every value finite) before touching HAL, and sends it to INSTANCE
 * through HAL pins, one block of up to BLOCK entries per axis per servo period, each command
 * acknowledged by the component's servo function, which copies it into the buffer it does not
 * play. The table becomes the played one at the next trial start (INSTANCE.table-pending). A
 * bad file: one line on stderr, exit status 1, and nothing sent: the active table stays.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "hal.h"
#include "rtapi.h"

#define MAGIC "@MAGIC@"
#define BLOCK @BLOCK@
#define TIMEOUT_S 5.0

static const char *inst, *file;
static int comp_id = -1;

static void die(const char *msg) {
  fprintf(stderr, "pdilc_ff_load: %s\n", msg);
  if (comp_id > 0) hal_exit(comp_id);
  exit(1);
}

/* ---- the table file ---- */
static double *tx, *ty;
static unsigned long n_entries, layout;

static int next_line(FILE *f, char *buf, size_t size, long *line) {
  size_t len;
  if (!fgets(buf, (int)size, f)) return 0;
  ++*line;
  len = strlen(buf);
  if (len + 1 == size && buf[len - 1] != '\n') {
    char msg[600];
    snprintf(msg, sizeof msg, "%s: line %ld: longer than %lu characters: expected a table line",
             file, *line, (unsigned long)size - 2);
    die(msg);
  }
  while (len > 0 && (buf[len - 1] == '\n' || buf[len - 1] == '\r')) buf[--len] = 0;
  return 1;
}

static void read_table(void) {
  char buf[256], msg[800], *end;
  long line = 0;
  unsigned long i;
  FILE *f = fopen(file, "r");
  if (!f) {
    snprintf(msg, sizeof msg, "%s: cannot open: %s", file, strerror(errno));
    die(msg);
  }
  do {
    if (!next_line(f, buf, sizeof buf, &line)) {
      snprintf(msg, sizeof msg, "%s: line %ld: the file ends: expected '%s'", file, line + 1,
               MAGIC);
      die(msg);
    }
  } while (buf[0] == '#');
  if (strcmp(buf, MAGIC) != 0) {
    snprintf(msg, sizeof msg, "%s: line %ld: '%.60s': expected '%s'", file, line, buf, MAGIC);
    die(msg);
  }
  if (!next_line(f, buf, sizeof buf, &line) || sscanf(buf, "layout %lx", &layout) != 1) {
    snprintf(msg, sizeof msg, "%s: line %ld: expected 'layout 0xHHHHHHHH'", file, line);
    die(msg);
  }
  if (!next_line(f, buf, sizeof buf, &line) || sscanf(buf, "entries %lu", &n_entries) != 1 ||
      n_entries == 0 || n_entries > 100000000ul) {
    snprintf(msg, sizeof msg, "%s: line %ld: expected 'entries N', N >= 1", file, line);
    die(msg);
  }
  tx = malloc(n_entries * sizeof(double));
  ty = malloc(n_entries * sizeof(double));
  if (!tx || !ty) die("out of memory");
  for (i = 0; i < n_entries; ++i) {
    if (!next_line(f, buf, sizeof buf, &line)) {
      snprintf(msg, sizeof msg,
               "%s: line %ld: entry %lu: the file ends: expected %lu entries 'x y', then 'end' "
               "(truncated?)",
               file, line + 1, i, n_entries);
      die(msg);
    }
    errno = 0;
    tx[i] = strtod(buf, &end);
    if (end != buf) {
      char *y = end;
      ty[i] = strtod(y, &end);
      if (end == y) end = buf;
    }
    while (end != buf && (*end == ' ' || *end == '\t')) ++end;
    if (end == buf || *end != 0 || errno == ERANGE || !isfinite(tx[i]) || !isfinite(ty[i])) {
      snprintf(msg, sizeof msg, "%s: line %ld: entry %lu: '%.60s': expected two finite numbers x y",
               file, line, i, buf);
      die(msg);
    }
  }
  if (!next_line(f, buf, sizeof buf, &line) || strcmp(buf, "end") != 0) {
    snprintf(msg, sizeof msg, "%s: line %ld: expected 'end' after %lu entries", file, line,
             n_entries);
    die(msg);
  }
  if (next_line(f, buf, sizeof buf, &line)) {
    snprintf(msg, sizeof msg, "%s: line %ld: expected nothing after 'end'", file, line);
    die(msg);
  }
  fclose(f);
}

/* ---- HAL ---- */
struct pins {
  hal_u32_t *seq, *cmd, *index, *count, *ack, *entries, *layout;
  hal_bit_t *ok;
  hal_float_t *x[BLOCK], *y[BLOCK];
};
static struct pins *p;

/* Links this program's pin NAME and INSTANCE's pin load-NAME (or NAME, rt_own) to the signal
 * INSTANCE-load-NAME, created if it does not exist. */
static void link_pin(const char *name, hal_type_t type, int rt_own) {
  char sig[HAL_NAME_LEN + 1], mine[HAL_NAME_LEN + 1], theirs[HAL_NAME_LEN + 1], msg[400];
  int level = rtapi_get_msg_level();
  snprintf(sig, sizeof sig, "%s-load-%s", inst, name);
  snprintf(mine, sizeof mine, "%s-load.%s", inst, name);
  snprintf(theirs, sizeof theirs, rt_own ? "%s.%s" : "%s.load-%s", inst, name);
  /* The signal exists after an earlier load: then only the links are new (quietly). */
  rtapi_set_msg_level(RTAPI_MSG_NONE);
  (void)hal_signal_new(sig, type);
  rtapi_set_msg_level(level);
  if (hal_link(theirs, sig) != 0) {
    snprintf(msg, sizeof msg, "cannot link %s to %s: is %s a pdilc_ff instance (loadrt pdilc_ff "
             "names=%s)?", theirs, sig, inst, inst);
    die(msg);
  }
  if (hal_link(mine, sig) != 0) {
    snprintf(msg, sizeof msg, "cannot link %s to %s", mine, sig);
    die(msg);
  }
}

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* One command, answered by the servo function within TIMEOUT_S. */
static void command(unsigned cmd, unsigned index, unsigned count, const char *what) {
  const unsigned seq = *p->ack + 1u;
  const double t0 = now_s();
  char msg[400];
  *p->cmd = cmd;
  *p->index = index;
  *p->count = count;
  __sync_synchronize(); /* the block before the handshake */
  *p->seq = seq;
  while (*p->ack != seq) {
    struct timespec ts = {0, 100000}; /* 0.1 ms: a fraction of a servo period */
    if (now_s() - t0 > TIMEOUT_S) {
      snprintf(msg, sizeof msg, "%s: no answer from %s in %.0f s (%s): does its servo thread run?",
               file, inst, TIMEOUT_S, what);
      die(msg);
    }
    nanosleep(&ts, NULL);
  }
  __sync_synchronize();
  if (!*p->ok) {
    snprintf(msg, sizeof msg, "%s: %s refused the %s", file, inst, what);
    die(msg);
  }
}

int main(int argc, char **argv) {
  char name[HAL_NAME_LEN + 1], msg[600];
  unsigned long i, k, n;
  int r = 0, j;
  if (argc != 3) {
    fprintf(stderr, "usage: pdilc_ff_load INSTANCE FILE (e.g. tuned-ff tuned.table)\n");
    return 2;
  }
  inst = argv[1];
  file = argv[2];
  read_table(); /* all of it, before HAL sees anything */
  snprintf(name, sizeof name, "%s-load", inst);
  comp_id = hal_init(name);
  if (comp_id < 0) {
    snprintf(msg, sizeof msg, "hal_init(%s) failed: is HAL running, and no other loader of %s?",
             name, inst);
    comp_id = -1;
    die(msg);
  }
  p = hal_malloc(sizeof *p);
  if (!p) die("hal_malloc failed");
  r |= hal_pin_u32_newf(HAL_OUT, &p->seq, comp_id, "%s.seq", name);
  r |= hal_pin_u32_newf(HAL_OUT, &p->cmd, comp_id, "%s.cmd", name);
  r |= hal_pin_u32_newf(HAL_OUT, &p->index, comp_id, "%s.index", name);
  r |= hal_pin_u32_newf(HAL_OUT, &p->count, comp_id, "%s.count", name);
  r |= hal_pin_u32_newf(HAL_IN, &p->ack, comp_id, "%s.ack", name);
  r |= hal_pin_bit_newf(HAL_IN, &p->ok, comp_id, "%s.ok", name);
  r |= hal_pin_u32_newf(HAL_IN, &p->entries, comp_id, "%s.entries", name);
  r |= hal_pin_u32_newf(HAL_IN, &p->layout, comp_id, "%s.layout", name);
  for (j = 0; j < BLOCK && r == 0; ++j) {
    r |= hal_pin_float_newf(HAL_OUT, &p->x[j], comp_id, "%s.x-%02d", name, j);
    r |= hal_pin_float_newf(HAL_OUT, &p->y[j], comp_id, "%s.y-%02d", name, j);
  }
  if (r != 0) die("cannot create the loader's pins");
  hal_ready(comp_id);
  /* What the component answers first; then the commands, load-seq last, set to the last
   * acknowledged value so that linking it is no command. */
  link_pin("ack", HAL_U32, 0);
  link_pin("ok", HAL_BIT, 0);
  link_pin("entries", HAL_U32, 1);
  link_pin("layout", HAL_U32, 1);
  for (j = 0; j < BLOCK; ++j) {
    char px[16], py[16];
    snprintf(px, sizeof px, "x-%02d", j);
    snprintf(py, sizeof py, "y-%02d", j);
    link_pin(px, HAL_FLOAT, 0);
    link_pin(py, HAL_FLOAT, 0);
  }
  link_pin("cmd", HAL_U32, 0);
  link_pin("index", HAL_U32, 0);
  link_pin("count", HAL_U32, 0);
  *p->seq = *p->ack;
  link_pin("seq", HAL_U32, 0);
  *p->seq = *p->ack;
  if (*p->entries != n_entries) {
    snprintf(msg, sizeof msg, "%s: %lu entries: expected %u, the table size of %s", file,
             n_entries, (unsigned)*p->entries, inst);
    die(msg);
  }
  if (*p->layout != layout) {
    snprintf(msg, sizeof msg,
             "%s: layout 0x%08lx: expected 0x%08x, the layout of %s (a table of another grid, "
             "rests or trajectory: export it from a config of the same tune)",
             file, layout, (unsigned)*p->layout, inst);
    die(msg);
  }
  command(1, 0, 0, "begin");
  for (i = 0; i < n_entries; i += n) {
    n = n_entries - i < BLOCK ? n_entries - i : BLOCK;
    for (k = 0; k < n; ++k) {
      *p->x[k] = tx[i + k];
      *p->y[k] = ty[i + k];
    }
    command(2, (unsigned)i, (unsigned)n, "block");
  }
  command(3, (unsigned)layout, 0, "commit");
  printf("pdilc_ff_load: %s: %lu entries loaded into %s; played from the next trial start\n",
         file, n_entries, inst);
  hal_exit(comp_id);
  return 0;
}
)C";

}  // namespace

std::string linuxcnc_loader_source(const ExportedController& c) {
  std::string s = replace_all(kSource, "@MAGIC@", linuxcnc::kTableMagic);
  s = replace_all(s, "@BLOCK@", std::to_string(linuxcnc::kLoadBlock));
  return "/*\n" +
         comment_block(export_preamble(c, "HAL user component pdilc_ff_load (C source)"), " * ") +
         " */\n" + s;
}

}  // namespace pdilc
