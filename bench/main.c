/* tbn-bench: every hot loop of libtbn beside memcpy and the peers. */
#include "bench.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "bench_ctx.h"
#include "internal.h"

static const bench_module modules[] = {
    { "basis", bench_basis },
    { "frame", bench_frame },
    { "vertex", bench_vertex },
    { "mikk", bench_mikk },
    { "height", bench_height },
    { "encode", bench_encode },
    { "texel", bench_texel },
    { "bvh", bench_bvh },
    { "mip", bench_mip },
    { "bake", bench_bake },
};

static void cpu_name(char *out, size_t n)
{
    FILE *f = fopen("/proc/cpuinfo", "r");
    char line[256];
    snprintf(out, n, "unknown CPU");
    if (!f)
        return;
    while (fgets(line, sizeof line, f)) {
        char *colon = strchr(line, ':');
        if (strncmp(line, "model name", 10) == 0 && colon) {
            size_t len;
            colon += 2;
            len = strcspn(colon, "\n");
            snprintf(out, n, "%.*s", (int)len, colon);
            break;
        }
    }
    fclose(f);
}

static void usage(FILE *to)
{
    fprintf(to, "usage: tbn-bench [--list] [--only NAME] [--size N] [--csv] [--quick]\n"
                "  --list       list the bench modules\n"
                "  --only NAME  run the rows whose group starts with NAME (e.g. height, encode/oct)\n"
                "  --size N     override the full input size (triangles, vertices, normals or map side)\n"
                "  --csv        comma-separated output\n"
                "  --quick      tiny inputs and short timings, to check that every bench runs\n");
}

int main(int argc, char **argv)
{
    bench_ctx ctx;
    char cpu[128];
    size_t i;
    int a;

    memset(&ctx, 0, sizeof ctx);
    for (a = 1; a < argc; a++) {
        if (strcmp(argv[a], "--list") == 0) {
            for (i = 0; i < sizeof modules / sizeof modules[0]; i++)
                printf("%s\n", modules[i].name);
            return 0;
        } else if (strcmp(argv[a], "--only") == 0 && a + 1 < argc) {
            ctx.only = argv[++a];
        } else if (strcmp(argv[a], "--size") == 0 && a + 1 < argc) {
            char *end;
            unsigned long long v = strtoull(argv[++a], &end, 10);
            if (*end || v == 0) {
                fprintf(stderr, "tbn-bench: --size takes a positive whole number\n");
                return 2;
            }
            ctx.size = (size_t)v;
        } else if (strcmp(argv[a], "--csv") == 0) {
            ctx.csv = 1;
        } else if (strcmp(argv[a], "--quick") == 0) {
            ctx.quick = 1;
        } else if (strcmp(argv[a], "--help") == 0 || strcmp(argv[a], "-h") == 0) {
            usage(stdout);
            return 0;
        } else {
            usage(stderr);
            return 2;
        }
    }

    cpu_name(cpu, sizeof cpu);
    printf("# tbn-bench %s: %s, %ld cores online; %s %s; CFLAGS %s; SIMD %s%s\n", tbn_version_string(), cpu,
           sysconf(_SC_NPROCESSORS_ONLN), TBN_BENCH_CC, __VERSION__, TBN_BENCH_CFLAGS, tbni_simd_name(),
           ctx.quick ? "; --quick" : "");
    printf("# single thread; inputs touched before timing; median of 9 samples, 3 with --quick (min beside it);\n"
           "# x memcpy = time / time of a memcpy moving the same bytes; x libtbn = time / libtbn's time\n");
    if (ctx.csv)
        printf("group,size,candidate,items_per_s,unit,ns_per_item_median,ns_per_item_min,gb_per_s,x_memcpy,x_libtbn,note\n");
    else
        printf("%-38s %-16s %-14s %16s %9s %9s %7s %7s %7s\n", "group", "size", "candidate", "rate",
               "ns/item", "min", "GB/s", "xmemcpy", "xlibtbn");
    for (i = 0; i < sizeof modules / sizeof modules[0]; i++)
        modules[i].run(&ctx);
    if (ctx.failures) {
        fprintf(stderr, "tbn-bench: %d correctness checks failed\n", ctx.failures);
        return 1;
    }
    return 0;
}
