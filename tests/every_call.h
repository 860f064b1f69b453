/* One call of every public function on fixed inputs, with the outputs kept in
 * one struct, so the thread test can compare runs byte for byte. Shared by
 * test_threads.c; inputs are built once and only read afterwards. */
#ifndef TBN_EVERY_CALL_H
#define TBN_EVERY_CALL_H

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "tbn.h"

enum { EC_SEG_U = 24, EC_SEG_V = 12, EC_VERTS = (EC_SEG_U + 1) * (EC_SEG_V + 1),
       EC_INDICES = EC_SEG_U * EC_SEG_V * 6, EC_MAP = 48, EC_NORMALS = 257, EC_ENCODINGS = 12,
       EC_BVH_BYTES = 200 + 168 * (EC_INDICES / 3), EC_RAYS = 257 };

typedef struct every_input {
    float positions[EC_VERTS * 3], normals[EC_VERTS * 3], texcoords[EC_VERTS * 2];
    uint32_t indices[EC_INDICES];
    uint8_t height8[EC_MAP * EC_MAP];
    float height32[EC_MAP * EC_MAP];
    float unit_normals[EC_NORMALS * 3];
    unsigned char bvh[EC_BVH_BYTES]; /* the sphere's, shared by every thread's rays */
} every_input;

typedef struct every_output {
    int status[64];
    float basis[6];
    float vertex[3][EC_VERTS * 4];
    float mikk[EC_INDICES * 4];
    uint8_t rgba8[EC_MAP * EC_MAP * 4];
    float rgb32[EC_MAP * EC_MAP * 3];
    uint8_t rg8_rows[EC_MAP * EC_MAP * 2];
    float bump[8];
    uint8_t codes[EC_ENCODINGS][EC_NORMALS * 12];
    float decoded[EC_ENCODINGS][EC_NORMALS * 3];
    float oct[5];
    float frame[9], to[3], from[3], light[EC_VERTS * 3], perturb[3], blinn[3], displaced[3];
    float sample[4];
    float displaced_mesh[EC_VERTS * 3];
    const char *strings[2];
    tbn_texel texels[EC_MAP * EC_MAP];
    float surface_point[12];
    uint8_t tangent_map[EC_MAP * EC_MAP * 4];
    uint8_t object_map[EC_MAP * EC_MAP * 4];
    tbn_hit hits[2][EC_RAYS]; /* into the shared BVH, and into the thread's own */
    int hit[2][EC_RAYS];
    uint8_t mip[EC_MAP * EC_MAP];
    float mip_lengths[EC_MAP * EC_MAP / 4];
    uint8_t blended[EC_MAP * EC_MAP * 4];
    float blend_one[3];
    uint8_t baked[EC_MAP * EC_MAP * 4];
    float baked_heights[EC_MAP * EC_MAP];
    size_t bake_misses;
    float cage[EC_VERTS * 3];
} every_output;

static inline void every_input_build(every_input *in)
{
    unsigned i, j;
    size_t k = 0;
    uint64_t state = 0x9E3779B97F4A7C15ULL;
    for (j = 0; j <= EC_SEG_V; j++)
        for (i = 0; i <= EC_SEG_U; i++) {
            size_t v = (size_t)j * (EC_SEG_U + 1) + i;
            double u = (double)i / EC_SEG_U, t = (double)j / EC_SEG_V;
            double phi = 2 * 3.14159265358979 * u, theta = 3.14159265358979 * t;
            in->positions[3 * v] = (float)(sin(theta) * cos(phi));
            in->positions[3 * v + 1] = (float)cos(theta);
            in->positions[3 * v + 2] = (float)(sin(theta) * sin(phi));
            memcpy(in->normals + 3 * v, in->positions + 3 * v, 3 * sizeof(float));
            in->texcoords[2 * v] = (float)u;
            in->texcoords[2 * v + 1] = (float)t;
        }
    for (j = 0; j < EC_SEG_V; j++)
        for (i = 0; i < EC_SEG_U; i++) {
            uint32_t a = j * (EC_SEG_U + 1) + i, b = a + 1, c = a + EC_SEG_U + 1, d = c + 1;
            in->indices[k++] = a; in->indices[k++] = c; in->indices[k++] = b;
            in->indices[k++] = b; in->indices[k++] = c; in->indices[k++] = d;
        }
    for (k = 0; k < EC_MAP * EC_MAP; k++) {
        state ^= state >> 12; state ^= state << 25; state ^= state >> 27;
        in->height8[k] = (uint8_t)((state * 0x2545F4914F6CDD1DULL) >> 56);
        in->height32[k] = (float)in->height8[k] / 255.0f;
    }
    for (k = 0; k < EC_NORMALS; k++) {
        double z = 1 - 2 * (k + 0.5) / EC_NORMALS, r = sqrt(1 - z * z), a = 2.39996323 * (double)k;
        in->unit_normals[3 * k] = (float)(r * cos(a));
        in->unit_normals[3 * k + 1] = (float)(r * sin(a));
        in->unit_normals[3 * k + 2] = (float)z;
    }
    {
        tbn_mesh mesh;
        memset(&mesh, 0, sizeof mesh);
        mesh.positions = in->positions;
        mesh.vertex_count = EC_VERTS;
        mesh.indices = in->indices;
        mesh.index_count = EC_INDICES;
        (void)tbn_bvh_build(&mesh, in->bvh, sizeof in->bvh);
    }
}

/* The shared sphere as a tbn_mesh. */
static inline tbn_mesh every_mesh(const every_input *in)
{
    tbn_mesh mesh;
    memset(&mesh, 0, sizeof mesh);
    mesh.positions = in->positions;
    mesh.normals = in->normals;
    mesh.texcoords = in->texcoords;
    mesh.vertex_count = EC_VERTS;
    mesh.indices = in->indices;
    mesh.index_count = EC_INDICES;
    return mesh;
}

/* The shared sphere as a surface with these tangents. */
static inline tbn_surface every_surface(const tbn_mesh *mesh, const float *tangents, int per_corner,
                                        tbn_pixel_frame pixel_frame)
{
    tbn_surface surface;
    memset(&surface, 0, sizeof surface);
    surface.mesh = *mesh;
    surface.tangents = tangents;
    surface.tangents_per_corner = per_corner;
    surface.pixel_frame = pixel_frame;
    return surface;
}

/* Calls every public function once; scratch must hold scratch_size bytes. */
static inline void every_call(const every_input *in, every_output *out, void *scratch, size_t scratch_size)
{
    const tbn_mesh mesh = every_mesh(in);
    tbn_image h8 = { (void *)(uintptr_t)in->height8, EC_MAP, EC_MAP, 0, TBN_FORMAT_R8 };
    tbn_image h32 = { (void *)(uintptr_t)in->height32, EC_MAP, EC_MAP, 0, TBN_FORMAT_R32F };
    tbn_image n8 = { out->rgba8, EC_MAP, EC_MAP, 0, TBN_FORMAT_RGBA8 };
    tbn_image n32 = { out->rgb32, EC_MAP, EC_MAP, 0, TBN_FORMAT_RGB32F };
    tbn_image nrg = { out->rg8_rows, EC_MAP, EC_MAP, 0, TBN_FORMAT_RG8 };
    tbn_height_options options;
    int s = 0, e;
    const float light[4] = { 2, 3, 4, 1 };

    memset(out, 0, sizeof *out);

    out->strings[0] = tbn_status_string(TBN_E_RANGE);
    out->strings[1] = tbn_version_string();
    out->status[s++] = tbn_triangle_basis(in->positions, in->positions + 3 * 30, in->positions + 3 * 31,
                                          in->texcoords, in->texcoords + 2 * 30, in->texcoords + 2 * 31,
                                          out->basis, out->basis + 3);
    out->status[s++] = tbn_vertex_tangents(&mesh, TBN_WEIGHT_LENGYEL, out->vertex[0], scratch, scratch_size);
    out->status[s++] = tbn_vertex_tangents(&mesh, TBN_WEIGHT_AREA, out->vertex[1], scratch, scratch_size);
    out->status[s++] = tbn_vertex_tangents(&mesh, TBN_WEIGHT_ANGLE, out->vertex[2], scratch, scratch_size);
    out->status[s++] = tbn_mikk_tangents(&mesh, out->mikk, scratch, scratch_size);

    tbn_height_options_default(&options);
    options.filter = TBN_FILTER_SOBEL;
    out->status[s++] = tbn_height_to_normal(&h8, &options, &n8);
    options.filter = TBN_FILTER_SOBEL5;
    options.green = TBN_GREEN_DOWN;
    options.wrap_u = TBN_WRAP_MIRROR;
    out->status[s++] = tbn_height_to_normal(&h32, &options, &n32);
    out->status[s++] = tbn_height_to_normal_rows(&h8, NULL, &nrg, 0, EC_MAP / 2);
    out->status[s++] = tbn_height_to_normal_rows(&h8, NULL, &nrg, EC_MAP / 2, EC_MAP);
    out->status[s++] = tbn_height_bump(&h8, &options, 0.3f, 0.7f, &out->bump[0], &out->bump[1]);
    out->status[s++] = tbn_height_bump(&h32, NULL, 0.01f, 0.99f, &out->bump[2], &out->bump[3]);

    for (e = 0; e < EC_ENCODINGS; e++) {
        out->status[s++] = tbn_encode_normals((tbn_encoding)e, in->unit_normals, EC_NORMALS, 0, out->codes[e]);
        out->status[s++] = tbn_decode_normals((tbn_encoding)e, out->codes[e], EC_NORMALS, out->decoded[e], 0);
        (void)tbn_encoding_size((tbn_encoding)e);
    }
    tbn_oct_encode(in->unit_normals + 30, out->oct);
    tbn_oct_decode(out->oct, out->oct + 2);

    tbn_frame(in->normals + 3 * 40, out->vertex[0] + 4 * 40, out->frame);
    tbn_to_tangent(out->frame, light, out->to);
    tbn_from_tangent(out->frame, out->to, out->from);
    out->status[s++] = tbn_light_to_tangent(&mesh, out->vertex[1], light, out->light);
    tbn_bump_perturb(in->normals + 3 * 40, out->frame, out->frame + 3, 0.2f, -0.1f, out->perturb);
    tbn_bump_blinn(out->frame, out->frame + 3, 0.05f, 0.02f, out->blinn);
    tbn_displace(in->positions + 3 * 40, in->normals + 3 * 40, 0.8f, 0.1f, 0.5f, out->displaced);
    out->sample[0] = tbn_sample_bilinear(&h8, 0.25f, 0.75f, TBN_WRAP_REPEAT, TBN_WRAP_CLAMP);
    out->sample[1] = tbn_sample_bilinear(&h32, -0.1f, 1.3f, TBN_WRAP_MIRROR, TBN_WRAP_REPEAT);
    out->status[s++] = tbn_displace_mesh(&mesh, &h8, 0.1f, 0.5f, TBN_WRAP_REPEAT, TBN_WRAP_CLAMP,
                                         out->displaced_mesh);

    {
        /* The sphere's UV layout, padded; its Sobel map (n8, here read as an
         * object-space map) into tangent space through MikkTSpace frames,
         * and back. */
        tbn_surface surface = every_surface(&mesh, out->mikk, 1, TBN_PIXEL_MIKK);
        tbn_image tangent = { out->tangent_map, EC_MAP, EC_MAP, 0, TBN_FORMAT_RGBA8 };
        tbn_image object = { out->object_map, EC_MAP, EC_MAP, 0, TBN_FORMAT_RGBA8 };
        out->status[s++] = tbn_texel_map(&mesh, EC_MAP, EC_MAP, 0, EC_MAP / 3, out->texels);
        out->status[s++] = tbn_texel_map(&mesh, EC_MAP, EC_MAP, EC_MAP / 3, EC_MAP, out->texels);
        out->status[s++] = tbn_texel_dilate(&mesh, out->texels, EC_MAP, EC_MAP, 2, scratch, scratch_size);
        (void)tbn_texel_dilate_scratch_size(EC_MAP, EC_MAP);
        out->status[s++] = tbn_surface_point(&surface, 17, 0.25f, 0.5f, out->surface_point, out->surface_point + 3);
        out->status[s++] = tbn_object_to_tangent_map(&surface, out->texels, &n8, TBN_GREEN_UP, &tangent, 0, EC_MAP);
        surface.tangents = out->vertex[2];
        surface.tangents_per_corner = 0;
        surface.pixel_frame = TBN_PIXEL_VERTEX_BITANGENT;
        out->status[s++] = tbn_tangent_to_object_map(&surface, out->texels, &tangent, TBN_GREEN_DOWN, &object, 0,
                                                     EC_MAP);
    }
    {
        /* Rays from points inside the sphere along the unit normals, into the
         * shared BVH and into one built in scratch. */
        int k, b;
        (void)tbn_bvh_size(&mesh);
        out->status[s++] = tbn_bvh_build(&mesh, scratch, scratch_size);
        for (b = 0; b < 2; b++)
            for (k = 0; k < EC_RAYS; k++) {
                const float *d = in->unit_normals + 3 * k;
                float o[3] = { 0.3f * d[1], -0.2f * d[2], 0.1f * d[0] };
                out->hit[b][k] = tbn_bvh_raycast(b ? scratch : (const void *)in->bvh, o, d, 0.0f, INFINITY,
                                                 &out->hits[b][k]);
            }
        /* A mip level of the Sobel map with its lengths, and the tangent map
         * over it. */
        tbn_image mip = { out->mip, EC_MAP / 2, EC_MAP / 2, 0, TBN_FORMAT_RGBA8 };
        tbn_image lengths = { out->mip_lengths, EC_MAP / 2, EC_MAP / 2, 0, TBN_FORMAT_R32F };
        tbn_image tangent = { out->tangent_map, EC_MAP, EC_MAP, 0, TBN_FORMAT_RGBA8 };
        tbn_image blended = { out->blended, EC_MAP, EC_MAP, 0, TBN_FORMAT_RGBA8 };
        out->status[s++] = tbn_normal_mip(&n8, &mip, &lengths);
        out->status[s++] = tbn_blend_normal_maps(TBN_BLEND_RNM, &n8, &tangent, &blended);
        tbn_blend_normal(TBN_BLEND_WHITEOUT, in->unit_normals + 3, in->unit_normals + 6, out->blend_one);
    }
    {
        /* The sphere baked onto itself through the shared BVH, with rays
         * along its smoothed cage and 2 x 2 rays a texel. */
        tbn_surface low = every_surface(&mesh, out->mikk, 1, TBN_PIXEL_MIKK);
        tbn_bake_options bake;
        tbn_image baked = { out->baked, EC_MAP, EC_MAP, 0, TBN_FORMAT_RGBA8 };
        tbn_image heights = { out->baked_heights, EC_MAP, EC_MAP, 0, TBN_FORMAT_R32F };
        out->status[s++] = tbn_average_normals(&mesh, out->cage, scratch, scratch_size);
        tbn_bake_options_default(&bake);
        bake.ray_normals = out->cage;
        bake.supersample = 2;
        out->status[s++] = tbn_bake_rows(&low, out->texels, &mesh, in->bvh, &bake, &baked, NULL, &heights, 0,
                                         EC_MAP, &out->bake_misses);
        out->status[s++] = tbn_bake_rows_with_misses(&low, out->texels, &mesh, in->bvh, &bake, NULL, NULL,
                                                     &heights, NULL, 0, EC_MAP, NULL);
    }
}

static inline size_t every_scratch_size(const every_input *in)
{
    const tbn_mesh mesh = every_mesh(in);
    size_t a = tbn_vertex_tangents_scratch_size(EC_VERTS), b = tbn_mikk_scratch_size(&mesh);
    size_t c = tbn_texel_dilate_scratch_size(EC_MAP, EC_MAP), d = tbn_bvh_size(&mesh);
    a = a > b ? a : b;
    a = a > d ? a : d;
    d = tbn_average_normals_scratch_size(EC_VERTS);
    a = a > d ? a : d;
    return a > c ? a : c;
}

#endif
