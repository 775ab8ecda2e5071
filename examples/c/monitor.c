/* monitor.c: the aerofdi monitor, through its C ABI, over a CSV flight on standard input.
 *
 * Prints what `aerofdi monitor --summary` prints: one line per detection, declaration and clear,
 * then the closing count. The model is compiled in (aerofdi_model.c from `aerofdi export`); the
 * flight is read as the CLI reads it: a header row, each signal from its column (the model's
 * reading: column name, scale, offset), the sample rule on the converted values, empty cells
 * missing (the monitor skips such a sample), times increasing.
 *
 * Not read as the CLI reads them: quoted fields (refused with an error), and numbers in forms
 * that strtod takes and Rust does not (hexadecimal floats, "nan(...)").
 *
 *   monitor [--method maha-pr|maha-tr|rbe-pr|rbe-tr] [--repeat K] < flight.csv
 *
 * --repeat K: afterwards, run the used rows K more times through the monitor (reset before each
 * pass) and print to standard error the CPU time per step (the process's CPU clock, so that
 * other processes on a shared machine do not count) and the monitor's size in bytes.
 *
 * Build it with examples/c/build.sh MODEL.json OUT. */
#define _POSIX_C_SOURCE 200809L

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "aerofdi.h"
#include "aerofdi_model.h"

static void fail(const char *what, size_t line, const char *detail) {
    if (line > 0) {
        fprintf(stderr, "error: <stdin>: line %zu: %s%s\n", line, what, detail);
    } else {
        fprintf(stderr, "error: %s%s\n", what, detail);
    }
    exit(1);
}

static void *grow(void *items, size_t *capacity, size_t needed, size_t size) {
    if (needed <= *capacity) {
        return items;
    }
    size_t wanted = *capacity ? *capacity * 2 : 1024;
    while (wanted < needed) {
        wanted *= 2;
    }
    void *grown = realloc(items, wanted * size);
    if (grown == NULL) {
        fail("out of memory", 0, "");
    }
    *capacity = wanted;
    return grown;
}

/* Splits `line` in place at commas into `fields` (trimmed of blanks); returns their count. */
static size_t split(char *line, char ***fields, size_t *capacity, size_t number) {
    size_t count = 0;
    char *start = line;
    for (;;) {
        char *end = strchr(start, ',');
        if (end != NULL) {
            *end = '\0';
        }
        while (isspace((unsigned char)*start)) {
            start++;
        }
        size_t len = strlen(start);
        while (len > 0 && isspace((unsigned char)start[len - 1])) {
            start[--len] = '\0';
        }
        if (start[0] == '"') {
            fail("quoted fields are not supported by this example", number, "");
        }
        *fields = grow(*fields, capacity, count + 1, sizeof **fields);
        (*fields)[count++] = start;
        if (end == NULL) {
            return count;
        }
        start = end + 1;
    }
}

/* A cell's number: NaN when empty, an error when it is not a number. */
static double number(const char *text, size_t line, const char *column) {
    if (text[0] == '\0') {
        return NAN;
    }
    char *end = NULL;
    double value = strtod(text, &end);
    if (end == text || *end != '\0') {
        char detail[512];
        snprintf(detail, sizeof detail, "`%s` is not a number (column `%s`)", text, column);
        fail("", line, detail);
    }
    return value;
}

static size_t find_column(char **names, size_t count, const char *name) {
    size_t found = count;
    for (size_t k = 0; k < count; k++) {
        if (strcmp(names[k], name) == 0) {
            if (found != count) {
                fail("a column appears more than once in the header: ", 0, name);
            }
            found = k;
        }
    }
    if (found == count) {
        fail("column not found in the header: ", 0, name);
    }
    return found;
}

static int holds(const AerofdiCondition *c, double x) {
    switch (c->comparison) {
    case AEROFDI_GREATER: return x > c->value;
    case AEROFDI_GREATER_EQUAL: return x >= c->value;
    case AEROFDI_LESS: return x < c->value;
    case AEROFDI_LESS_EQUAL: return x <= c->value;
    }
    return 0;
}

static const char *const METHODS[4] = {"maha-pr", "maha-tr", "rbe-pr", "rbe-tr"};

static void check(AerofdiStatus status, size_t line) {
    if (status != AEROFDI_STATUS_OK) {
        fail("aerofdi: ", line, aerofdi_status_message(status));
    }
}

int main(int argc, char **argv) {
    AerofdiMethod method = AEROFDI_METHOD_RBE_TR;
    long repeat = 0;
    for (int k = 1; k < argc; k++) {
        if (strcmp(argv[k], "--method") == 0 && k + 1 < argc) {
            const char *name = argv[++k];
            method = 4;
            for (AerofdiMethod j = 0; j < 4; j++) {
                if (strcmp(name, METHODS[j]) == 0) {
                    method = j;
                }
            }
            if (method == 4) {
                fail("unknown method (use maha-pr, maha-tr, rbe-pr or rbe-tr): ", 0, name);
            }
        } else if (strcmp(argv[k], "--repeat") == 0 && k + 1 < argc) {
            repeat = strtol(argv[++k], NULL, 10);
        } else {
            fail("usage: monitor [--method NAME] [--repeat K] < flight.csv", 0, "");
        }
    }

    const AerofdiModel *model = &aerofdi_model;
    const AerofdiReading *reading = &aerofdi_model_reading;
    const size_t n = model->n, m = model->m;

    /* The monitor lives in memory the caller owns: here from malloc (aligned for a double);
     * flight software would use a static buffer of this size. */
    size_t bytes = 0;
    check(aerofdi_monitor_size(model, method, &bytes), 0);
    void *buffer = malloc(bytes);
    if (buffer == NULL) {
        fail("out of memory", 0, "");
    }
    AerofdiMonitor *monitor = NULL;
    check(aerofdi_monitor_init(model, method, buffer, bytes, &monitor), 0);

    char *line = NULL;
    size_t line_capacity = 0, line_number = 0, field_capacity = 0;
    char **fields = NULL;
    ssize_t got;
    size_t header_fields = 0, time_col = 0;
    size_t *cols = malloc(reading->columns_len * sizeof *cols);
    double *values = malloc(reading->columns_len * sizeof *values);
    char *header_copy = NULL;
    char **names = NULL;
    size_t names_capacity = 0;
    while ((got = getline(&line, &line_capacity, stdin)) > 0) {
        line_number++;
        line[strcspn(line, "\r\n")] = '\0';
        if (line[0] != '\0') {
            break;
        }
    }
    if (got <= 0) {
        fail("the input is empty: no header row", 0, "");
    }
    header_copy = strdup(line);
    header_fields = split(header_copy, &names, &names_capacity, line_number);
    time_col = find_column(names, header_fields, reading->time_column);
    for (size_t k = 0; k < reading->columns_len; k++) {
        cols[k] = find_column(names, header_fields, reading->columns[k].name);
    }

    size_t rows = 0, used = 0, segments = 0, skipped = 0, alarms = 0, detections = 0;
    size_t declarations = 0, clears = 0;
    double last_time = NAN;
    /* The used rows, kept for --repeat. */
    double *kept = NULL;
    size_t kept_capacity = 0, kept_rows = 0;
    const size_t width = 1 + n + m;
    while ((got = getline(&line, &line_capacity, stdin)) > 0) {
        line_number++;
        line[strcspn(line, "\r\n")] = '\0';
        if (line[0] == '\0') {
            continue;
        }
        size_t count = split(line, &fields, &field_capacity, line_number);
        if (count != header_fields) {
            char detail[128];
            snprintf(detail, sizeof detail, "%zu fields, but the header has %zu", count,
                     header_fields);
            fail("", line_number, detail);
        }
        double time = number(fields[time_col], line_number, reading->time_column);
        if (!isfinite(time)) {
            fail("the time is not a finite number", line_number, "");
        }
        if (!isnan(last_time) && time <= last_time) {
            fail("the time is not after the previous row's: rows must be in increasing time "
                 "order, without duplicates", line_number, "");
        }
        last_time = time;
        rows++;
        for (size_t k = 0; k < reading->columns_len; k++) {
            const AerofdiColumn *c = &reading->columns[k];
            double raw = number(fields[cols[k]], line_number, c->name);
            values[k] = (c->scale == 1.0 && c->offset == 0.0) ? raw : raw * c->scale + c->offset;
        }
        int use = 1;
        for (size_t k = 0; k < reading->conditions_len; k++) {
            const AerofdiCondition *c = &reading->conditions[k];
            use = use && holds(c, values[c->column]);
        }
        if (!use) {
            continue;
        }
        used++;
        if (repeat > 0) {
            kept = grow(kept, &kept_capacity, (kept_rows + 1) * width, sizeof *kept);
            kept[kept_rows * width] = time;
            memcpy(&kept[kept_rows * width + 1], values, (n + m) * sizeof *values);
            kept_rows++;
        }
        AerofdiEvent e;
        check(aerofdi_monitor_step(monitor, time, values, n, values + n, m, &e), line_number);
        segments += e.new_segment;
        skipped += e.skipped;
        alarms += e.alarm;
        if (e.kinds & AEROFDI_EVENT_CLEARED) {
            clears++;
            printf("t = %.2f s: fault on %s cleared\n", time, model->sensor_names[e.cleared_sensor]);
        }
        if (e.kinds & AEROFDI_EVENT_DETECTED) {
            detections++;
            printf("t = %.2f s: fault detected\n", time);
        }
        if (e.kinds & AEROFDI_EVENT_DECLARED) {
            declarations++;
            int s = e.declared_sensor;
            printf("t = %.2f s: fault declared on %s (amplitude ", time, model->sensor_names[s]);
            if (isnan(e.amplitude)) {
                printf("unknown");
            } else {
                printf("%+.4f %s", e.amplitude, model->sensor_units[s]);
            }
            printf("), %.2f s after detection at t = %.2f s\n", time - e.detected_at,
                   e.detected_at);
        }
    }
    if (declarations == 0) {
        printf("no fault declared\n");
    }
    printf("%zu rows, %zu used by the sample rule in %zu segment(s), %zu skipped (missing "
           "values), detector alarm on %zu, %zu detection(s), %zu declaration(s), %zu clear(s), "
           "method %s\n",
           rows, used, segments, skipped, alarms, detections, declarations, clears,
           METHODS[method]);
    fflush(stdout);

    if (repeat > 0 && kept_rows > 0) {
        struct timespec start, stop;
        AerofdiEvent e;
        clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &start);
        for (long pass = 0; pass < repeat; pass++) {
            check(aerofdi_monitor_reset(monitor), 0);
            for (size_t k = 0; k < kept_rows; k++) {
                const double *row = &kept[k * width];
                check(aerofdi_monitor_step(monitor, row[0], row + 1, n, row + 1 + n, m, &e), 0);
            }
        }
        clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &stop);
        double ns = (stop.tv_sec - start.tv_sec) * 1e9 + (stop.tv_nsec - start.tv_nsec);
        fprintf(stderr,
                "%.0f ns of CPU time per step (%ld passes over %zu samples, method %s, n = %zu, m = %zu); "
                "monitor %zu bytes\n",
                ns / ((double)repeat * (double)kept_rows), repeat, kept_rows, METHODS[method], n,
                m, bytes);
    }
    free(kept);
    free(fields);
    free(names);
    free(header_copy);
    free(values);
    free(cols);
    free(line);
    free(buffer);
    return 0;
}
