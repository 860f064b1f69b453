/*
 * Baking a detailed mesh into a low surface's maps (tbn_bake_rows) and the
 * smoothed cage of split normals (tbn_average_normals).
 *
 * - The tangent-space output is the map conversions' exact inverse of the
 *   pixel frame (tbni_surface_tangent_of), evaluated at each ray's own
 *   barycentrics, so a bake and tbn_object_to_tangent_map of the same
 *   object-space normals agree up to the float rounding of those normals.
 * - Everything a ray needs is formed in double from the stored floats; only
 *   the ray itself is rounded to float, as tbn_bvh_raycast takes it.
 * - Nothing is written before every texel of the rows has been checked, so
 *   a failed call leaves the images as they were; after that the loop cannot
 *   fail.
 */
#include "texel_internal.h"
#include "bvh_internal.h"
#include "normal_texel.h"

#include <float.h>

void tbn_bake_options_default(tbn_bake_options *options)
{
    if (!options)
        return;
    options->max_front = 0.0f;
    options->max_rear = 0.0f;
    options->smooth = 1;
    options->green = TBN_GREEN_UP;
    options->ray_normals = NULL;
    options->ray_normals_stride = 0;
    options->supersample = 1;
}

/* ---- The smoothed cage ---- */

/* The scratch, from its first 8-byte boundary (scratch may have any
 * alignment): a table of 2^k slots (k the least with 2^k >= 2 n) holding
 * the first vertex of each distinct position, per vertex the first vertex
 * with its position, and per vertex a double sum (used by first vertices
 * only), itself on an 8-byte boundary. */
typedef struct cage_layout {
    size_t slots, table_bytes, first_bytes, sums_offset, total;
} cage_layout;

static bool cage_layout_of(size_t vertex_count, cage_layout *l)
{
    size_t slots = 1, part, sums_bytes;
    if (vertex_count == 0 || vertex_count > (size_t)UINT32_MAX - 1u)
        return false;
    while (slots < vertex_count || slots - vertex_count < vertex_count) {
        if (slots > SIZE_MAX / 2)
            return false;
        slots *= 2;
    }
    l->slots = slots;
    if (!tbni_size_mul(slots, sizeof(uint32_t), &l->table_bytes) ||
        !tbni_size_mul(vertex_count, sizeof(uint32_t), &l->first_bytes) ||
        !tbni_size_mul(vertex_count, 3 * sizeof(double), &sums_bytes) ||
        !tbni_size_add(l->table_bytes, l->first_bytes, &part) || !tbni_size_add(part, 7, &part))
        return false;
    l->sums_offset = part & ~(size_t)7;
    if (!tbni_size_add(l->sums_offset, sums_bytes, &part) || !tbni_size_add(part, 7, &l->total))
        return false;
    return true;
}

size_t tbn_average_normals_scratch_size(size_t vertex_count)
{
    cage_layout l;
    return cage_layout_of(vertex_count, &l) ? l.total : 0;
}

static uint32_t position_hash(const uint32_t bits[3])
{
    uint64_t h = (uint64_t)bits[0] * 0x9E3779B97F4A7C15u;
    h ^= (uint64_t)bits[1] + 0x7F4A7C159E3779B9u + (h << 6) + (h >> 2);
    h *= 0xBF58476D1CE4E5B9u;
    h ^= (uint64_t)bits[2] + (h >> 31);
    h *= 0x94D049BB133111EBu;
    return (uint32_t)(h >> 32);
}

tbn_status tbn_average_normals(const tbn_mesh *mesh, float *out_normals, void *scratch, size_t scratch_size)
{
    tbni_mesh m;
    cage_layout l;
    tbn_status status;
    uint32_t *table, *first_of;
    unsigned char *sums_bytes;
    size_t i, mask;
    if (!mesh || !out_normals)
        return TBN_E_NULL;
    status = tbni_mesh_check_vertices(mesh, TBNI_NEED_POSITIONS | TBNI_NEED_NORMALS, &m);
    if (status != TBN_OK)
        return status;
    if (!cage_layout_of(m.vertex_count, &l) ||
        tbni_check_array(out_normals, m.vertex_count, 0, 3 * sizeof(float)) != TBN_OK)
        return TBN_E_RANGE;
    if (!scratch || scratch_size < l.total)
        return TBN_E_SCRATCH;
    {
        unsigned char *base = (unsigned char *)scratch;
        base += (8 - (uintptr_t)base % 8) % 8;
        table = (uint32_t *)(void *)base;
        first_of = (uint32_t *)(void *)(base + l.table_bytes);
        sums_bytes = base + l.sums_offset;
    }
    {
        double (*sums)[3] = (double (*)[3])(void *)sums_bytes;
        mask = l.slots - 1;
        for (i = 0; i < l.slots; i++)
            table[i] = UINT32_MAX;
        /* Each vertex finds the first vertex with its position's bits and adds
         * its normal to that vertex's sum. */
        for (i = 0; i < m.vertex_count; i++) {
            float p[3], n[3];
            uint32_t bits[3], slot;
            tbni_load3(m.positions, m.positions_stride, i, p);
            memcpy(bits, p, sizeof bits);
            slot = position_hash(bits) & (uint32_t)mask;
            for (;;) {
                uint32_t owner = table[slot];
                if (owner == UINT32_MAX) {
                    table[slot] = (uint32_t)i;
                    sums[i][0] = sums[i][1] = sums[i][2] = 0.0;
                    first_of[i] = (uint32_t)i;
                    break;
                }
                {
                    float q[3];
                    tbni_load3(m.positions, m.positions_stride, owner, q);
                    if (memcmp(p, q, sizeof p) == 0) {
                        first_of[i] = owner;
                        break;
                    }
                }
                slot = (slot + 1) & (uint32_t)mask;
            }
            tbni_load3(m.normals, m.normals_stride, i, n);
            if (tbni_isfinite3(n)) {
                double *s = sums[first_of[i]];
                s[0] += (double)n[0];
                s[1] += (double)n[1];
                s[2] += (double)n[2];
            }
        }
        for (i = 0; i < m.vertex_count; i++) {
            double v[3];
            float out[3];
            memcpy(v, sums[first_of[i]], sizeof v);
            if (!tbni_normalize_fast_d(v)) {
                float n[3];
                tbni_load3(m.normals, m.normals_stride, i, n);
                tbni_widen3(n, v);
                if (!tbni_isfinite3(n) || !tbni_normalize_fast_d(v)) {
                    v[0] = 0.0;
                    v[1] = 0.0;
                    v[2] = 1.0;
                }
            }
            tbni_narrow3(v, out);
            tbni_putf(out_normals + 3 * i, out, 3);
        }
    }
    return TBN_OK;
}

/* ---- The bake ---- */

typedef struct bake_output {
    unsigned char *pixels;
    size_t stride, bytes;
    tbn_format format;
} bake_output;

typedef struct bake_job {
    tbni_surface low;
    tbni_mesh high;
    tbni_bvh_view bvh;
    tbni_bvh_kernel_fn cast;
    tbni_bvh_kernel2_fn cast2;
    const tbn_texel *texels;
    uint32_t width, height;
    bake_output tangent, object, displacement, miss;
    bool has_tangent, has_object, has_displacement, has_miss;
    double front;
    float t_max;
    bool smooth;
    double green;              /* -1 for TBN_GREEN_UP: the stored y is -y */
    const unsigned char *ray_normals;
    size_t ray_normals_stride;
    uint32_t supersample;
} bake_job;

/* What a texel's rays add up to. */
typedef struct texel_sum {
    double tangent[3], object[3], displacement;
    uint32_t rays, missed;
} texel_sum;

/* One triangle of the low surface, loaded once for all its texels. */
typedef struct low_triangle {
    tbni_corners corners;
    float ray_normal[3][3];
    /* (b1, b2) per texel step in u and v (the column and row steps), for
     * sub-texel rays; usable is false when the UV triangle has no inverse. */
    tbni_bary_map steps;
    bool usable;
} low_triangle;

static void load_triangle(const bake_job *job, uint32_t tri, low_triangle *lt)
{
    int k;
    tbni_surface_corners(&job->low, tri, &lt->corners);
    if (job->ray_normals)
        for (k = 0; k < 3; k++)
            tbni_load3(job->ray_normals, job->ray_normals_stride,
                       tbni_corner_vertex(&job->low.mesh, 3 * (size_t)tri + (size_t)k), lt->ray_normal[k]);
    lt->usable = false;
    if (job->supersample > 1) {
        float uv[3][2];
        for (k = 0; k < 3; k++)
            tbni_load2(job->low.mesh.texcoords, job->low.mesh.texcoords_stride,
                       tbni_corner_vertex(&job->low.mesh, 3 * (size_t)tri + (size_t)k), uv[k]);
        lt->usable = tbni_bary_map_of((const float(*)[2])uv, 1.0 / (double)job->width, 1.0 / (double)job->height,
                                      &lt->steps);
    }
}

/* The detailed mesh's normal at a hit; false when its corners cannot be
 * read or it has no direction. */
static bool hit_normal(const bake_job *job, const tbn_hit *hit, double n[3])
{
    size_t v[3];
    int k;
    for (k = 0; k < 3; k++) {
        v[k] = tbni_corner_vertex(&job->high, 3 * (size_t)hit->triangle + (size_t)k);
        if (v[k] >= job->high.vertex_count)
            return false;
    }
    if (job->smooth) {
        float c[3][3];
        double w[3];
        w[1] = (double)hit->b1;
        w[2] = (double)hit->b2;
        w[0] = 1.0 - w[1] - w[2];
        for (k = 0; k < 3; k++)
            tbni_load3(job->high.normals, job->high.normals_stride, v[k], c[k]);
        tbni_interpolate(w, c[0], c[1], c[2], 3, n);
        if (tbni_normalize_fast_d(n))
            return true;
    }
    {
        float p[3][3];
        double a[3], b[3], e1[3], e2[3];
        for (k = 0; k < 3; k++)
            tbni_load3(job->high.positions, job->high.positions_stride, v[k], p[k]);
        for (k = 0; k < 3; k++) {
            a[k] = (double)p[0][k];
            b[k] = (double)p[1][k];
            e1[k] = b[k] - a[k];
            e2[k] = (double)p[2][k] - a[k];
        }
        tbni_cross3d(e1, e2, n);
        return tbni_normalize_fast_d(n);
    }
}

/* A ray of the bake between its set-up and its result: where it starts on
 * the low surface, and the ray itself. */
typedef struct bake_ray {
    const low_triangle *lt;
    float b1, b2;
    double p[3], n[3];
    float origin[3], direction[3];
    bool surface;  /* the low surface has a position and a normal here */
    bool castable; /* ... and the ray's origin is finite */
} bake_ray;

/* The ray at (b1, b2) of lt's triangle. Nothing is added to a sum yet, so
 * that the rays of a texel add up in their order whatever is cast with
 * them. */
static void ray_begin(const bake_job *job, const low_triangle *lt, float b1, float b2, bake_ray *ray)
{
    const tbni_corners *c = &lt->corners;
    double w[3], d[3];
    int k;
    ray->lt = lt;
    ray->b1 = b1;
    ray->b2 = b2;
    w[1] = (double)b1;
    w[2] = (double)b2;
    w[0] = 1.0 - w[1] - w[2];
    tbni_interpolate(w, c->n[0], c->n[1], c->n[2], 3, ray->n);
    tbni_interpolate(w, c->p[0], c->p[1], c->p[2], 3, ray->p);
    ray->surface = tbni_normalize_fast_d(ray->n) && isfinite(ray->p[0] + ray->p[1] + ray->p[2]);
    ray->castable = false;
    if (!ray->surface)
        return;
    memcpy(d, ray->n, sizeof d);
    if (job->ray_normals) {
        tbni_interpolate(w, lt->ray_normal[0], lt->ray_normal[1], lt->ray_normal[2], 3, d);
        if (!tbni_normalize_fast_d(d))
            memcpy(d, ray->n, sizeof d);
    }
    for (k = 0; k < 3; k++) {
        ray->origin[k] = (float)(ray->p[k] + job->front * d[k]);
        ray->direction[k] = (float)-d[k];
    }
    ray->castable = tbni_isfinite3(ray->origin);
}

/* The ray's result (hit NULL: a miss) added to sum. */
static void ray_end(const bake_job *job, const bake_ray *ray, const tbn_hit *hit, texel_sum *sum)
{
    double hn[3];
    int k;
    sum->rays++;
    if (!ray->surface) {
        sum->missed++;
        sum->tangent[2] += 1.0;
        sum->object[2] += 1.0;
        return;
    }
    if (hit && hit_normal(job, hit, hn)) {
        double v[3], hit_p[3], disp = 0.0;
        if (job->has_tangent) {
            tbni_surface_tangent_of(&ray->lt->corners, job->low.pixel_frame, ray->b1, ray->b2, hn, v);
            for (k = 0; k < 3; k++)
                sum->tangent[k] += v[k];
        }
        for (k = 0; k < 3; k++) {
            sum->object[k] += hn[k];
            hit_p[k] = (double)ray->origin[k] + (double)hit->t * (double)ray->direction[k];
            disp += (hit_p[k] - ray->p[k]) * ray->n[k];
        }
        sum->displacement += disp;
        return;
    }
    sum->missed++;
    sum->tangent[2] += 1.0;
    for (k = 0; k < 3; k++)
        sum->object[k] += ray->n[k];
}

/* Two rays cast together (tbni_bvh_cast2) where both can be, their results
 * added to their sums in order; one ray alone where count is 1. */
static void cast_rays(const bake_job *job, const bake_ray *rays, int count, texel_sum *const sums[2])
{
    tbn_hit hit[2];
    int found[2] = { 0, 0 }, i;
    /* Read only where found, which compilers cannot always see. */
    memset(hit, 0, sizeof hit);
    if (count == 2 && rays[0].castable && rays[1].castable) {
        const float origin[2][3] = { { rays[0].origin[0], rays[0].origin[1], rays[0].origin[2] },
                                     { rays[1].origin[0], rays[1].origin[1], rays[1].origin[2] } };
        const float direction[2][3] = { { rays[0].direction[0], rays[0].direction[1], rays[0].direction[2] },
                                        { rays[1].direction[0], rays[1].direction[1], rays[1].direction[2] } };
        tbni_bvh_cast2(&job->bvh, job->cast, job->cast2, origin, direction, 0.0f, job->t_max, hit, found);
    } else {
        for (i = 0; i < count; i++)
            if (rays[i].castable)
                found[i] = tbni_bvh_cast(&job->bvh, job->cast, rays[i].origin, rays[i].direction, 0.0f,
                                         job->t_max, &hit[i]);
    }
    for (i = 0; i < count; i++)
        ray_end(job, &rays[i], found[i] == 1 ? &hit[i] : NULL, sums[i]);
}

/* The texel's vector: one ray's unit vector as it is, a sum normalised. */
static void unit_or_z(double v[3], uint32_t rays, float out[3])
{
    if (rays == 1 || tbni_normalize_fast_d(v)) {
        tbni_narrow3(v, out);
    } else {
        out[0] = 0.0f;
        out[1] = 0.0f;
        out[2] = 1.0f;
    }
}

static void store_texel(const bake_job *job, size_t r, size_t c, texel_sum *sum)
{
    if (job->has_tangent) {
        float v[3];
        unit_or_z(sum->tangent, sum->rays, v);
        v[1] *= (float)job->green;
        tbni_write_texel(job->tangent.pixels + r * job->tangent.stride + c * job->tangent.bytes,
                         job->tangent.format, v);
    }
    if (job->has_object) {
        float v[3];
        unit_or_z(sum->object, sum->rays, v);
        tbni_write_texel(job->object.pixels + r * job->object.stride + c * job->object.bytes, job->object.format,
                         v);
    }
    if (job->has_displacement) {
        float d = (float)(sum->displacement / (double)sum->rays);
        memcpy(job->displacement.pixels + r * job->displacement.stride + c * sizeof(float), &d, sizeof d);
    }
    if (job->has_miss) {
        double f = (double)sum->missed / (double)sum->rays;
        unsigned char *px = job->miss.pixels + r * job->miss.stride + c * job->miss.bytes;
        if (job->miss.format == TBN_FORMAT_R8) {
            *px = (unsigned char)(f * 255.0 + 0.5);
        } else {
            float ff = (float)f;
            memcpy(px, &ff, sizeof ff);
        }
    }
}

/* A texel waiting for the ray it is cast with. */
typedef struct waiting_texel {
    size_t r, c;
    int slot;
    float b1, b2;
} waiting_texel;

/* The low triangle of slot `slot` loaded for tri, unless it holds it. */
static const low_triangle *triangle_in(const bake_job *job, low_triangle lts[2], uint32_t loaded[2], int slot,
                                       uint32_t tri)
{
    if (loaded[slot] != tri) {
        loaded[slot] = tri;
        load_triangle(job, tri, &lts[slot]);
    }
    return &lts[slot];
}

/* The waiting texels w[0 .. count) (count 1 or 2, one ray each) cast
 * together and stored; returns how many missed. */
static size_t cast_waiting(const bake_job *job, const low_triangle lts[2], const waiting_texel *w, int count)
{
    texel_sum sum[2];
    texel_sum *const sums[2] = { &sum[0], &sum[1] };
    bake_ray rays[2];
    size_t misses = 0;
    int i;
    memset(sum, 0, sizeof sum);
    ray_begin(job, &lts[w[0].slot], w[0].b1, w[0].b2, &rays[0]);
    if (count == 2)
        ray_begin(job, &lts[w[1].slot], w[1].b1, w[1].b2, &rays[1]);
    else
        rays[1] = rays[0]; /* not cast: only initialised */
    cast_rays(job, rays, count, sums);
    for (i = 0; i < count; i++) {
        misses += sum[i].missed > 0;
        store_texel(job, w[i].r, w[i].c, &sum[i]);
    }
    return misses;
}

/* Texels of one ray go two by two (tbni_bvh_cast2); a supersampled texel's
 * rays go two by two within it. */
static size_t run(const bake_job *job, uint32_t row_begin, uint32_t row_end)
{
    low_triangle lts[2];
    uint32_t loaded[2] = { TBN_NO_TRIANGLE, TBN_NO_TRIANGLE }, n = job->supersample;
    waiting_texel waiting[2];
    int n_waiting = 0;
    size_t r, c, misses = 0;
    for (r = row_begin; r < row_end; r++)
        for (c = 0; c < job->width; c++) {
            const tbn_texel *t = &job->texels[r * job->width + c];
            const low_triangle *lt;
            int slot;
            if (t->triangle == TBN_NO_TRIANGLE)
                continue;
            /* A slot holding the triangle, else one the waiting texel does
             * not need. */
            slot = loaded[0] == t->triangle ? 0
                   : loaded[1] == t->triangle ? 1
                   : n_waiting                ? 1 - waiting[0].slot
                                              : 0;
            lt = triangle_in(job, lts, loaded, slot, t->triangle);
            if (n == 1 || !lt->usable) {
                waiting_texel *w = &waiting[n_waiting++];
                w->r = r;
                w->c = c;
                w->slot = slot;
                w->b1 = t->b1;
                w->b2 = t->b2;
                if (n_waiting == 2) {
                    misses += cast_waiting(job, lts, waiting, 2);
                    n_waiting = 0;
                }
            } else {
                texel_sum sum;
                texel_sum *const sums[2] = { &sum, &sum };
                bake_ray rays[2];
                uint32_t k, count = n * n;
                memset(&sum, 0, sizeof sum);
                for (k = 0; k < count; k += 2) {
                    int m = count - k >= 2 ? 2 : 1, i;
                    for (i = 0; i < m; i++) {
                        uint32_t ii = (k + (uint32_t)i) % n, jj = (k + (uint32_t)i) / n;
                        double du = ((double)ii + 0.5) / (double)n - 0.5;
                        double dv = ((double)jj + 0.5) / (double)n - 0.5;
                        float b1 = (float)((double)t->b1 + du * lt->steps.b1_c + dv * lt->steps.b1_r);
                        float b2 = (float)((double)t->b2 + du * lt->steps.b2_c + dv * lt->steps.b2_r);
                        ray_begin(job, lt, b1, b2, &rays[i]);
                    }
                    cast_rays(job, rays, m, sums);
                }
                misses += sum.missed > 0;
                store_texel(job, r, c, &sum);
            }
        }
    if (n_waiting)
        misses += cast_waiting(job, lts, waiting, n_waiting);
    return misses;
}

enum bake_role { ROLE_TANGENT, ROLE_OBJECT, ROLE_DISPLACEMENT, ROLE_MISS, ROLE_COUNT };

static bool role_takes(enum bake_role role, tbn_format f)
{
    switch (role) {
    case ROLE_TANGENT:
        return tbni_is_normal_format(f);
    case ROLE_OBJECT:
        return tbni_is_object_format(f);
    case ROLE_DISPLACEMENT:
        return f == TBN_FORMAT_R32F;
    default:
        return f == TBN_FORMAT_R8 || f == TBN_FORMAT_R32F;
    }
}

static tbn_status check_outputs(tbn_image *const images[ROLE_COUNT], bake_job *job)
{
    bake_output *outs[ROLE_COUNT];
    bool *has[ROLE_COUNT];
    size_t strides[ROLE_COUNT];
    const tbn_image *first = NULL;
    int i, j;
    outs[ROLE_TANGENT] = &job->tangent;
    outs[ROLE_OBJECT] = &job->object;
    outs[ROLE_DISPLACEMENT] = &job->displacement;
    outs[ROLE_MISS] = &job->miss;
    has[ROLE_TANGENT] = &job->has_tangent;
    has[ROLE_OBJECT] = &job->has_object;
    has[ROLE_DISPLACEMENT] = &job->has_displacement;
    has[ROLE_MISS] = &job->has_miss;
    for (i = 0; i < ROLE_COUNT; i++) {
        tbn_status status;
        *has[i] = images[i] != NULL;
        if (!images[i])
            continue;
        status = tbni_image_check(images[i], &strides[i]);
        if (status != TBN_OK)
            return status;
        if (!role_takes((enum bake_role)i, images[i]->format))
            return TBN_E_FORMAT;
        if (!first)
            first = images[i];
        else if (images[i]->width != first->width || images[i]->height != first->height)
            return TBN_E_RANGE;
        for (j = 0; j < i; j++)
            if (images[j] && tbni_images_overlap(images[i], strides[i], images[j], strides[j]))
                return TBN_E_RANGE;
        outs[i]->pixels = (unsigned char *)images[i]->pixels;
        outs[i]->stride = strides[i];
        outs[i]->bytes = tbni_format_bytes(images[i]->format);
        outs[i]->format = images[i]->format;
    }
    if (!first)
        return TBN_E_NULL;
    job->width = first->width;
    job->height = first->height;
    return TBN_OK;
}

static bool distance_valid(float d)
{
    return isfinite(d) && d >= 0.0f;
}

/* The texels of the rows: a triangle of low (whose three indices are in
 * range) or none, and finite barycentrics. */
static tbn_status check_texels(const bake_job *job, uint32_t row_begin, uint32_t row_end)
{
    const tbn_texel *texels = job->texels + (size_t)row_begin * job->width;
    size_t count = (size_t)(row_end - row_begin) * job->width, i;
    uint32_t last = TBN_NO_TRIANGLE;
    int k;
    if (!tbni_texels_valid_at(TBNI_LEVEL_BEST, texels, count, job->low.mesh.triangle_count))
        return TBN_E_RANGE;
    for (i = 0; i < count; i++) {
        uint32_t triangle = texels[i].triangle;
        if (triangle == TBN_NO_TRIANGLE || triangle == last)
            continue;
        for (k = 0; k < 3; k++)
            if (tbni_corner_vertex(&job->low.mesh, 3 * (size_t)triangle + (size_t)k) >= job->low.mesh.vertex_count)
                return TBN_E_RANGE;
        last = triangle;
    }
    return TBN_OK;
}

static tbn_status prepare(const tbn_surface *low, const tbn_texel *texels, const tbn_mesh *high, const void *bvh,
                          const tbn_bake_options *options, tbn_image *const images[ROLE_COUNT], uint32_t row_begin,
                          uint32_t row_end, bake_job *job)
{
    tbn_status status;
    double diagonal = 0.0, front, rear;
    int k;
    if (!low || !texels || !high || !bvh || !options)
        return TBN_E_NULL;
    memset(job, 0, sizeof *job);
    status = check_outputs(images, job);
    if (status != TBN_OK)
        return status;
    if (options->supersample == 0 || options->supersample > TBN_BAKE_MAX_SUPERSAMPLE ||
        !distance_valid(options->max_front) || !distance_valid(options->max_rear) ||
        (options->smooth != 0 && options->smooth != 1) || (unsigned)options->green > (unsigned)TBN_GREEN_DOWN)
        return TBN_E_RANGE;
    status = tbni_surface_check(low, TBNI_NEED_POSITIONS | (options->supersample > 1 ? TBNI_NEED_TEXCOORDS : 0u),
                                false, &job->low);
    if (status != TBN_OK)
        return status;
    if (options->ray_normals) {
        if (tbni_check_array(options->ray_normals, job->low.mesh.vertex_count, options->ray_normals_stride,
                             3 * sizeof(float)) != TBN_OK)
            return TBN_E_RANGE;
        job->ray_normals = (const unsigned char *)options->ray_normals;
        job->ray_normals_stride = tbni_stride(options->ray_normals_stride, 3 * sizeof(float));
    }
    status = tbni_mesh_check_unscanned(high, TBNI_NEED_POSITIONS | (options->smooth ? TBNI_NEED_NORMALS : 0u),
                                       &job->high);
    if (status != TBN_OK)
        return status;
    if (!tbni_bvh_view_of(bvh, &job->bvh) || (size_t)job->bvh.header.mesh_triangles != job->high.triangle_count)
        return TBN_E_RANGE;
    if (tbni_texel_rows_check(texels, job->width, job->height, row_begin, row_end) != TBN_OK)
        return TBN_E_RANGE;
    job->texels = texels;
    status = check_texels(job, row_begin, row_end);
    if (status != TBN_OK)
        return status;

    if (job->bvh.header.lo[0] <= job->bvh.header.hi[0]) {
        double e[3];
        for (k = 0; k < 3; k++)
            e[k] = (double)job->bvh.header.hi[k] - (double)job->bvh.header.lo[k];
        diagonal = tbni_length3d(e);
    }
    front = options->max_front > 0.0f ? (double)options->max_front : 0.01 * diagonal;
    rear = options->max_rear > 0.0f ? (double)options->max_rear : 0.01 * diagonal;
    job->front = front;
    job->t_max = (float)(front + rear);
    job->cast = tbni_bvh_kernel_of(TBNI_LEVEL_BEST);
    job->cast2 = tbni_bvh_kernel2_of(TBNI_LEVEL_BEST);
    job->smooth = options->smooth != 0;
    job->green = options->green == TBN_GREEN_UP ? -1.0 : 1.0;
    job->supersample = options->supersample;
    return TBN_OK;
}

tbn_status tbn_bake_rows_with_misses(const tbn_surface *low, const tbn_texel *texels, const tbn_mesh *high,
                                     const void *bvh, const tbn_bake_options *options, tbn_image *tangent_normals,
                                     tbn_image *object_normals, tbn_image *displacement, tbn_image *miss_map,
                                     uint32_t row_begin, uint32_t row_end, size_t *misses)
{
    bake_job job;
    tbn_image *images[ROLE_COUNT];
    tbn_status status;
    size_t missed;
    images[ROLE_TANGENT] = tangent_normals;
    images[ROLE_OBJECT] = object_normals;
    images[ROLE_DISPLACEMENT] = displacement;
    images[ROLE_MISS] = miss_map;
    status = prepare(low, texels, high, bvh, options, images, row_begin, row_end, &job);
    if (status != TBN_OK)
        return status;
    missed = run(&job, row_begin, row_end);
    if (misses)
        *misses = missed;
    return TBN_OK;
}

tbn_status tbn_bake_rows(const tbn_surface *low, const tbn_texel *texels, const tbn_mesh *high, const void *bvh,
                         const tbn_bake_options *options, tbn_image *tangent_normals, tbn_image *object_normals,
                         tbn_image *displacement, uint32_t row_begin, uint32_t row_end, size_t *misses)
{
    return tbn_bake_rows_with_misses(low, texels, high, bvh, options, tangent_normals, object_normals, displacement,
                                     NULL, row_begin, row_end, misses);
}
