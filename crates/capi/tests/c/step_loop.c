/* A C99 program written against forcegen.h alone, run by tests/c_api.rs.
 *
 *   step_loop POLICY DESIRED.csv OUT.csv   steps POLICY along DESIRED.csv (columns t and
 *                                          x_, v_, a_ of every policy axis) and writes
 *                                          t, f_<axis>..., status_<axis>... (%.17g)
 *   step_loop --bad-inputs POLICY BAD.fgp  the error contract: NULL pointers, a bad policy
 *                                          file (BAD.fgp), NaN states, small buffers
 *
 * Built with -DFG_COUNT_MALLOC, the loop also counts the calls to malloc and friends
 * made while stepping (every step must make none) and fails on any.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "forcegen.h"

#define MAX_AXES 16
#define MAX_COLS 64
#define MAX_LINE 8192

#ifdef FG_COUNT_MALLOC
/* The executable's allocator functions interpose the C library's for the whole process,
 * libforcegen included; they forward to glibc's own. */
extern void *__libc_malloc(size_t);
extern void *__libc_calloc(size_t, size_t);
extern void *__libc_realloc(void *, size_t);
extern void *__libc_memalign(size_t, size_t);
static volatile int counting = 0;
static volatile long allocations = 0;
void *malloc(size_t n) {
    if (counting) allocations++;
    return __libc_malloc(n);
}
void *calloc(size_t n, size_t m) {
    if (counting) allocations++;
    return __libc_calloc(n, m);
}
void *realloc(void *p, size_t n) {
    if (counting) allocations++;
    return __libc_realloc(p, n);
}
int posix_memalign(void **out, size_t align, size_t n) {
    if (counting) allocations++;
    *out = __libc_memalign(align, n);
    return *out ? 0 : 12;
}
void *aligned_alloc(size_t align, size_t n) {
    if (counting) allocations++;
    return __libc_memalign(align, n);
}
void *memalign(size_t align, size_t n) {
    if (counting) allocations++;
    return __libc_memalign(align, n);
}
#endif

static int failures = 0, checks = 0;

static void check(int ok, const char *what, const char *detail) {
    checks++;
    if (!ok) {
        failures++;
        fprintf(stderr, "FAILED: %s (%s)\n", what, detail ? detail : "");
    }
}

/* Splits `line` at commas in place; gives the number of fields. */
static int split(char *line, char **fields) {
    int n = 0;
    char *p = line;
    line[strcspn(line, "\r\n")] = '\0';
    while (n < MAX_COLS) {
        fields[n++] = p;
        p = strchr(p, ',');
        if (!p) break;
        *p++ = '\0';
    }
    return n;
}

static int column(char **names, int n, const char *prefix, const char *axis) {
    char want[128];
    snprintf(want, sizeof want, "%s%s", prefix, axis);
    for (int k = 0; k < n; k++) {
        if (strcmp(names[k], want) == 0) return k;
    }
    fprintf(stderr, "step_loop: no column `%s`\n", want);
    exit(2);
}

static int run(const char *policy_path, const char *desired, const char *out_path) {
    char err[512];
    fg_policy *p = NULL;
    int code = fg_policy_load(policy_path, &p, err, sizeof err);
    if (code != FG_OK) {
        fprintf(stderr, "step_loop: %s (code %d)\n", err, code);
        return 1;
    }
    size_t n = fg_policy_axes(p);
    if (n == 0 || n > MAX_AXES) return 1;
    char names[MAX_AXES][64];
    for (size_t i = 0; i < n; i++) {
        if (fg_policy_axis_name(p, i, names[i], sizeof names[i]) != FG_OK) return 1;
    }
    FILE *in = fopen(desired, "r");
    FILE *out = fopen(out_path, "w");
    if (!in || !out) {
        fprintf(stderr, "step_loop: cannot open %s or %s\n", desired, out_path);
        return 1;
    }
    static char line[MAX_LINE], header[MAX_LINE];
    char *cols[MAX_COLS];
    if (!fgets(header, sizeof header, in)) return 1;
    int ncols = split(header, cols);
    int tc = column(cols, ncols, "", "t");
    int xc[MAX_AXES], vc[MAX_AXES], ac[MAX_AXES];
    fprintf(out, "t");
    for (size_t i = 0; i < n; i++) {
        xc[i] = column(cols, ncols, "x_", names[i]);
        vc[i] = column(cols, ncols, "v_", names[i]);
        ac[i] = column(cols, ncols, "a_", names[i]);
        fprintf(out, ",f_%s", names[i]);
    }
    for (size_t i = 0; i < n; i++) fprintf(out, ",status_%s", names[i]);
    fprintf(out, "\n");

    fg_step_state *s = fg_step_state_new(p);
    double x[MAX_AXES], v[MAX_AXES], a[MAX_AXES], f[MAX_AXES];
    uint32_t st[MAX_AXES];
    long steps = 0;
    while (fgets(line, sizeof line, in)) {
        char *fields[MAX_COLS];
        int nf = split(line, fields);
        if (nf != ncols) {
            fprintf(stderr, "step_loop: row %ld has %d fields\n", steps + 1, nf);
            return 1;
        }
        for (size_t i = 0; i < n; i++) {
            x[i] = strtod(fields[xc[i]], NULL);
            v[i] = strtod(fields[vc[i]], NULL);
            a[i] = strtod(fields[ac[i]], NULL);
        }
#ifdef FG_COUNT_MALLOC
        counting = 1;
#endif
        code = fg_policy_step(p, s, x, v, a, f, st, err, sizeof err);
#ifdef FG_COUNT_MALLOC
        counting = 0;
#endif
        if (code != FG_OK) {
            fprintf(stderr, "step_loop: row %ld: %s (code %d)\n", steps + 1, err, code);
            return 1;
        }
        fprintf(out, "%s", fields[tc]);
        for (size_t i = 0; i < n; i++) fprintf(out, ",%.17g", f[i]);
        for (size_t i = 0; i < n; i++) fprintf(out, ",%u", (unsigned)st[i]);
        fprintf(out, "\n");
        steps++;
    }
    fg_step_state_free(s);
    fg_policy_free(p);
    fclose(in);
    if (fclose(out) != 0) return 1;
#ifdef FG_COUNT_MALLOC
    if (allocations != 0) {
        fprintf(stderr, "step_loop: %ld allocations in %ld steps\n", allocations, steps);
        return 1;
    }
    fprintf(stderr, "step_loop: %ld steps, no allocation\n", steps);
#endif
    return 0;
}

static int bad_inputs(const char *policy_path, const char *bad_path) {
    char err[256];
    char tiny[8];
    fg_policy *p = (fg_policy *)&err; /* overwritten with NULL on failure */

    /* Loading. */
    check(fg_policy_load(NULL, &p, err, sizeof err) == FG_ERR_NULL, "load NULL path", err);
    check(p == NULL, "load NULL path sets *out to NULL", NULL);
    check(strstr(err, "path") != NULL, "load NULL path names it", err);
    check(fg_policy_load(policy_path, NULL, err, sizeof err) == FG_ERR_NULL, "load NULL out",
          err);
    check(fg_policy_load("/nonexistent/policy.fgp", &p, err, sizeof err) == FG_ERR_IO,
          "load a missing file", err);
    check(strstr(err, "/nonexistent/policy.fgp") != NULL, "the message names the file", err);
    check(fg_policy_load(bad_path, &p, err, sizeof err) == FG_ERR_NOT_A_POLICY,
          "load a truncated policy file", err);
    check(strstr(err, "truncated") != NULL, "the message says truncated", err);
    check(p == NULL, "a failed load gives NULL", NULL);
    /* A message truncated to the buffer, still NUL-terminated. */
    memset(tiny, 'x', sizeof tiny);
    check(fg_policy_load(bad_path, &p, tiny, sizeof tiny) == FG_ERR_NOT_A_POLICY,
          "load with a small message buffer", NULL);
    check(tiny[sizeof tiny - 1] == '\0' && strlen(tiny) == sizeof tiny - 1,
          "the message is truncated and terminated", tiny);
    check(fg_policy_load(bad_path, &p, NULL, 0) == FG_ERR_NOT_A_POLICY, "load without a buffer",
          NULL);

    /* NULL everywhere else. */
    fg_policy_free(NULL);
    fg_step_state_free(NULL);
    check(fg_policy_axes(NULL) == 0, "axes of NULL", NULL);
    check(fg_step_state_new(NULL) == NULL, "state of NULL", NULL);
    check(fg_step_state_reset(NULL) == FG_ERR_NULL, "reset NULL", NULL);
    check(fg_policy_axis_name(NULL, 0, tiny, sizeof tiny) == FG_ERR_NULL, "name of NULL", NULL);

    if (fg_policy_load(policy_path, &p, err, sizeof err) != FG_OK) {
        fprintf(stderr, "step_loop: %s\n", err);
        return 1;
    }
    size_t n = fg_policy_axes(p);
    check(n == 2, "two axes", NULL);
    check(fg_policy_axis_name(p, 0, NULL, 8) == FG_ERR_NULL, "name into NULL", NULL);
    check(fg_policy_axis_name(p, n, tiny, sizeof tiny) == FG_ERR_ARGUMENT, "name past the end",
          NULL);
    check(fg_policy_axis_name(p, 0, tiny, 1) == FG_ERR_BUFFER_TOO_SMALL && tiny[0] == '\0',
          "name into one byte", NULL);
    check(fg_policy_axis_name(p, 0, tiny, 0) == FG_ERR_BUFFER_TOO_SMALL, "name into 0 bytes",
          NULL);
    check(fg_policy_axis_name(p, 0, tiny, sizeof tiny) == FG_OK && strcmp(tiny, "n") == 0,
          "name of axis 0", tiny);

    fg_step_state *s = fg_step_state_new(p);
    double x[2] = {0.001, 0.0}, v[2] = {0.0, 0.0}, a[2] = {0.0, 0.0};
    double f[2] = {-7.0, -7.0};
    uint32_t st[2] = {77, 77};
    const void *args[7] = {p, s, x, v, a, f, st};
    for (int k = 0; k < 7; k++) {
        const void *q[7];
        memcpy(q, args, sizeof q);
        q[k] = NULL;
        int code = fg_policy_step((const fg_policy *)q[0], (fg_step_state *)q[1],
                                  (const double *)q[2], (const double *)q[3],
                                  (const double *)q[4], (double *)q[5], (uint32_t *)q[6], err,
                                  sizeof err);
        check(code == FG_ERR_NULL, "step with a NULL argument", err);
    }
    check(f[0] == -7.0 && st[0] == 77, "a failed step writes nothing", NULL);

    x[1] = NAN;
    check(fg_policy_step(p, s, x, v, a, f, st, err, sizeof err) == FG_ERR_NON_FINITE_STATE,
          "step at a NaN position", err);
    check(strstr(err, "x_p") != NULL, "the message names x_p", err);
    check(f[0] == -7.0 && st[0] == 77, "a NaN step writes nothing", NULL);
    x[1] = 0.0;
    a[0] = INFINITY;
    check(fg_policy_step(p, s, x, v, a, f, st, NULL, 0) == FG_ERR_NON_FINITE_STATE,
          "step at an infinite acceleration, no message buffer", NULL);
    a[0] = 0.0;
    check(fg_policy_step(p, s, x, v, a, f, st, err, sizeof err) == FG_OK, "a good step", err);
    check(isfinite(f[0]) && isfinite(f[1]) && st[0] < 16 && st[1] < 16, "its outputs", NULL);
    check(err[0] == '\0', "success leaves an empty message", err);
    /* Far away: finite, flagged, clamped. */
    x[0] = 1000.0;
    check(fg_policy_step(p, s, x, v, a, f, st, err, sizeof err) == FG_OK, "a far step", err);
    check((st[0] & FG_STATUS_FAR) && (st[0] & FG_STATUS_OUT_OF_RANGE) && isfinite(f[0]),
          "a far step is flagged", NULL);
    check(fg_step_state_reset(s) == FG_OK, "reset", NULL);

    fg_step_state_free(s);
    fg_policy_free(p);
    printf("%d checks, %d failed\n", checks, failures);
    return failures == 0 ? 0 : 1;
}

int main(int argc, char **argv) {
    if (argc == 4 && strcmp(argv[1], "--bad-inputs") == 0) return bad_inputs(argv[2], argv[3]);
    if (argc == 4) return run(argv[1], argv[2], argv[3]);
    fprintf(stderr,
            "usage: step_loop POLICY DESIRED.csv OUT.csv | step_loop --bad-inputs POLICY "
            "BAD.fgp\n");
    return 2;
}
