/* loopfield for Godot 3 — a GDNative library over the runtime C ABI (loopfield.h) only.
 *
 * Registers the NativeScript class LoopField (a Reference): open a baked .lfld (res:// or an
 * absolute path), sample velocity(t, x) one point or a PoolVector3Array at a time, read the loop's
 * frame count, fps, bounds and info, and decode frame k as RGBF bytes for an Image / Texture3D
 * (through a frame player, which decodes frames played in order for less). Time is in frames, or in
 * seconds through the *_seconds methods (t = seconds * fps); any t, it loops.
 *
 * Failures never crash the engine: a method given bad arguments, or called before a successful
 * open(), returns null (or an empty array) and sets the error get_error() returns; open() returns
 * the lf_result code (0 on success). */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <gdnative_api_struct.gen.h>

#include "loopfield.h"

static const godot_gdnative_core_api_struct* api = NULL;
static const godot_gdnative_ext_nativescript_api_struct* nativescript = NULL;

typedef struct {
    lf_field field;
    lf_player player;
    int32_t frame_count;
    double fps;
    char error[512];
} LoopField;

/* ---- variants ---- */

static godot_variant nil(void) {
    godot_variant v;
    api->godot_variant_new_nil(&v);
    return v;
}

static void set_error(LoopField* self, const char* what) {
    snprintf(self->error, sizeof self->error, "%s", what);
    api->godot_print_error(self->error, "LoopField", __FILE__, __LINE__);
}

/* Checks the call's argument count and types; on a mismatch sets the error naming the method. */
static int check_args(LoopField* self, const char* method, int count, godot_variant** args, int expected,
                      const godot_variant_type* types, const char* signature) {
    int ok = count == expected;
    for (int i = 0; ok && i < expected; ++i) {
        const godot_variant_type t = api->godot_variant_get_type(args[i]);
        /* GDScript passes whole numbers as int where a float is asked for. */
        ok = t == types[i] || (types[i] == GODOT_VARIANT_TYPE_REAL && t == GODOT_VARIANT_TYPE_INT);
    }
    if (!ok) {
        char message[256];
        snprintf(message, sizeof message, "LoopField.%s: expected %s", method, signature);
        set_error(self, message);
    }
    return ok;
}

static int require_open(LoopField* self, const char* method) {
    if (self->field) return 1;
    char message[256];
    snprintf(message, sizeof message, "LoopField.%s: no field is open (open() a .lfld first)", method);
    set_error(self, message);
    return 0;
}

static void set_lf_error(LoopField* self, const char* method) {
    char message[512];
    snprintf(message, sizeof message, "LoopField.%s: %s", method, lf_last_error());
    set_error(self, message);
}

/* A path the C library can open: res:// and user:// through ProjectSettings.globalize_path. */
static void globalize(const godot_string* path, char* out, size_t size) {
    godot_string global;
    api->godot_string_new(&global);  /* ptrcall assigns the result into a live String */
    godot_object* settings = api->godot_global_get_singleton("ProjectSettings");
    godot_method_bind* bind = api->godot_method_bind_get_method("ProjectSettings", "globalize_path");
    const void* args[1] = {path};
    api->godot_method_bind_ptrcall(bind, settings, args, &global);
    godot_char_string utf8 = api->godot_string_utf8(&global);
    snprintf(out, size, "%s", api->godot_char_string_get_data(&utf8));
    api->godot_char_string_destroy(&utf8);
    api->godot_string_destroy(&global);
}

/* ---- instance ---- */

static void* create(godot_object* instance, void* data) {
    (void)instance, (void)data;
    LoopField* self = api->godot_alloc(sizeof(LoopField));
    memset(self, 0, sizeof *self);
    return self;
}

static void close_field(LoopField* self) {
    if (self->player) lf_player_release(self->player);
    if (self->field) lf_field_release(self->field);
    self->player = NULL;
    self->field = NULL;
}

static void destroy(godot_object* instance, void* data, void* user) {
    (void)instance, (void)data;
    close_field(user);
    api->godot_free(user);
}

/* ---- methods ---- */

#define METHOD(name) \
    static godot_variant m_##name(godot_object* instance, void* data, void* user, int count, godot_variant** args)
#define UNUSED (void)instance, (void)data

METHOD(open) {
    UNUSED;
    LoopField* self = user;
    godot_variant result;
    const godot_variant_type types[] = {GODOT_VARIANT_TYPE_STRING};
    if (!check_args(self, "open", count, args, 1, types, "open(path: String)")) {
        api->godot_variant_new_int(&result, LF_ERROR_INVALID_ARGUMENT);
        return result;
    }
    godot_string path = api->godot_variant_as_string(args[0]);
    char file[4096];
    globalize(&path, file, sizeof file);
    api->godot_string_destroy(&path);
    close_field(self);
    self->error[0] = '\0';
    lf_field field = NULL;
    lf_result r = lf_field_open(LF_HEADER_VERSION, file, NULL, &field);
    lf_field_info info;
    memset(&info, 0, sizeof info);
    info.size = sizeof info;
    if (r == LF_OK) r = lf_field_get_info(field, &info);
    if (r == LF_OK) {
        self->field = field;
        self->frame_count = info.frame_count;
        self->fps = info.fps;
    } else {
        set_lf_error(self, "open");
        if (field) lf_field_release(field);
    }
    api->godot_variant_new_int(&result, r);
    return result;
}

METHOD(get_error) {
    UNUSED, (void)count, (void)args;
    LoopField* self = user;
    godot_string text = api->godot_string_chars_to_utf8(self->error);
    godot_variant result;
    api->godot_variant_new_string(&result, &text);
    api->godot_string_destroy(&text);
    return result;
}

static godot_variant sample_at(LoopField* self, const char* method, double scale, int count, godot_variant** args) {
    const godot_variant_type types[] = {GODOT_VARIANT_TYPE_REAL, GODOT_VARIANT_TYPE_VECTOR3};
    if (!check_args(self, method, count, args, 2, types, "(t: float, point: Vector3)") || !require_open(self, method))
        return nil();
    const double t = api->godot_variant_as_real(args[0]) * scale;
    const godot_vector3 p = api->godot_variant_as_vector3(args[1]);
    const float xyz[3] = {api->godot_vector3_get_axis(&p, GODOT_VECTOR3_AXIS_X),
                          api->godot_vector3_get_axis(&p, GODOT_VECTOR3_AXIS_Y),
                          api->godot_vector3_get_axis(&p, GODOT_VECTOR3_AXIS_Z)};
    float v[3];
    if (lf_sample(self->field, t, xyz, v) != LF_OK) {
        set_lf_error(self, method);
        return nil();
    }
    godot_vector3 out;
    api->godot_vector3_new(&out, v[0], v[1], v[2]);
    godot_variant result;
    api->godot_variant_new_vector3(&result, &out);
    return result;
}

static godot_variant sample_batch_at(LoopField* self, const char* method, double scale, int count, godot_variant** args) {
    const godot_variant_type types[] = {GODOT_VARIANT_TYPE_REAL, GODOT_VARIANT_TYPE_POOL_VECTOR3_ARRAY};
    godot_pool_vector3_array out;
    api->godot_pool_vector3_array_new(&out);
    if (check_args(self, method, count, args, 2, types, "(t: float, points: PoolVector3Array)") &&
        require_open(self, method)) {
        const double t = api->godot_variant_as_real(args[0]) * scale;
        godot_pool_vector3_array in = api->godot_variant_as_pool_vector3_array(args[1]);
        const godot_int n = api->godot_pool_vector3_array_size(&in);
        api->godot_pool_vector3_array_resize(&out, n);
        /* A godot_vector3 is three floats (real_t is float in Godot 3): the arrays are float[3 n]. */
        godot_pool_vector3_array_read_access* r = api->godot_pool_vector3_array_read(&in);
        godot_pool_vector3_array_write_access* w = api->godot_pool_vector3_array_write(&out);
        const lf_result result = lf_sample_batch(self->field, t, (const float*)api->godot_pool_vector3_array_read_access_ptr(r),
                                                 (uint64_t)n, (float*)api->godot_pool_vector3_array_write_access_ptr(w));
        api->godot_pool_vector3_array_write_access_destroy(w);
        api->godot_pool_vector3_array_read_access_destroy(r);
        api->godot_pool_vector3_array_destroy(&in);
        if (result != LF_OK) {
            set_lf_error(self, method);
            api->godot_pool_vector3_array_resize(&out, 0);
        }
    }
    godot_variant v;
    api->godot_variant_new_pool_vector3_array(&v, &out);
    api->godot_pool_vector3_array_destroy(&out);
    return v;
}

METHOD(sample) {
    UNUSED;
    return sample_at(user, "sample", 1.0, count, args);
}
METHOD(sample_seconds) {
    UNUSED;
    LoopField* self = user;
    return sample_at(self, "sample_seconds", self->field ? self->fps : 1.0, count, args);
}
METHOD(sample_batch) {
    UNUSED;
    return sample_batch_at(user, "sample_batch", 1.0, count, args);
}
METHOD(sample_batch_seconds) {
    UNUSED;
    LoopField* self = user;
    return sample_batch_at(self, "sample_batch_seconds", self->field ? self->fps : 1.0, count, args);
}

METHOD(frame_count) {
    UNUSED, (void)count, (void)args;
    LoopField* self = user;
    godot_variant v;
    api->godot_variant_new_int(&v, self->field ? self->frame_count : 0);
    return v;
}

METHOD(fps) {
    UNUSED, (void)count, (void)args;
    LoopField* self = user;
    godot_variant v;
    api->godot_variant_new_real(&v, self->field ? self->fps : 0.0);
    return v;
}

METHOD(bounds) {
    UNUSED, (void)count, (void)args;
    LoopField* self = user;
    if (!require_open(self, "bounds")) return nil();
    lf_field_info info;
    memset(&info, 0, sizeof info);
    info.size = sizeof info;
    lf_field_get_info(self->field, &info);
    godot_vector3 position, size;
    api->godot_vector3_new(&position, (float)info.bounds_min[0], (float)info.bounds_min[1], (float)info.bounds_min[2]);
    api->godot_vector3_new(&size, (float)(info.bounds_max[0] - info.bounds_min[0]),
                           (float)(info.bounds_max[1] - info.bounds_min[1]), (float)(info.bounds_max[2] - info.bounds_min[2]));
    godot_aabb box;
    api->godot_aabb_new(&box, &position, &size);
    godot_variant v;
    api->godot_variant_new_aabb(&v, &box);
    return v;
}

static void put(godot_dictionary* d, const char* key, godot_variant* value) {
    godot_string k = api->godot_string_chars_to_utf8(key);
    godot_variant kv;
    api->godot_variant_new_string(&kv, &k);
    api->godot_dictionary_set(d, &kv, value);
    api->godot_variant_destroy(&kv);
    api->godot_variant_destroy(value);
    api->godot_string_destroy(&k);
}
static void put_int(godot_dictionary* d, const char* key, int64_t value) {
    godot_variant v;
    api->godot_variant_new_int(&v, value);
    put(d, key, &v);
}
static void put_real(godot_dictionary* d, const char* key, double value) {
    godot_variant v;
    api->godot_variant_new_real(&v, value);
    put(d, key, &v);
}
static void put_string(godot_dictionary* d, const char* key, const char* value) {
    godot_string s = api->godot_string_chars_to_utf8(value);
    godot_variant v;
    api->godot_variant_new_string(&v, &s);
    api->godot_string_destroy(&s);
    put(d, key, &v);
}
static void put_vector(godot_dictionary* d, const char* key, double x, double y, double z) {
    godot_vector3 p;
    api->godot_vector3_new(&p, (float)x, (float)y, (float)z);
    godot_variant v;
    api->godot_variant_new_vector3(&v, &p);
    put(d, key, &v);
}

METHOD(info) {
    UNUSED, (void)count, (void)args;
    LoopField* self = user;
    if (!require_open(self, "info")) return nil();
    lf_field_info info;
    memset(&info, 0, sizeof info);
    info.size = sizeof info;
    lf_field_get_info(self->field, &info);
    static const char* codecs[] = {"raw", "half", "quant8", "quant16", "zfp3d", "zfp4d", "pred"};
    godot_dictionary d;
    api->godot_dictionary_new(&d);
    put_int(&d, "frame_count", info.frame_count);
    put_real(&d, "fps", info.fps);
    put_vector(&d, "dims", info.grid.dims[0], info.grid.dims[1], info.grid.dims[2]);
    put_vector(&d, "origin", info.grid.origin[0], info.grid.origin[1], info.grid.origin[2]);
    put_real(&d, "voxel_size", info.grid.voxel_size);
    put_string(&d, "codec", info.codec >= 0 && info.codec <= 6 ? codecs[info.codec] : "unknown");
    put_real(&d, "tolerance", info.tolerance);
    put_real(&d, "max_speed", info.max_speed);
    put_real(&d, "max_rel_error", info.max_rel_error);
    put_int(&d, "asset_bytes", (int64_t)info.asset_bytes);
    put_int(&d, "dense_bytes", (int64_t)info.dense_bytes);
    const char* provenance = "";
    lf_field_get_provenance(self->field, &provenance);
    put_string(&d, "provenance", provenance);
    godot_variant v;
    api->godot_variant_new_dictionary(&v, &d);
    api->godot_dictionary_destroy(&d);
    return v;
}

/* Frame k (any integer, taken mod K) as nx * ny * nz RGBF pixels (3 float32 each, x fastest, then
 * y, then z): Image.create_from_data(nx, ny * nz, ...) or one layer per z for a Texture3D. */
METHOD(decode_frame) {
    UNUSED;
    LoopField* self = user;
    const godot_variant_type types[] = {GODOT_VARIANT_TYPE_INT};
    godot_pool_byte_array out;
    api->godot_pool_byte_array_new(&out);
    if (check_args(self, "decode_frame", count, args, 1, types, "decode_frame(k: int)") && require_open(self, "decode_frame")) {
        const int64_t k = api->godot_variant_as_int(args[0]);
        const int32_t K = self->frame_count;
        const int32_t frame = (int32_t)(((k % K) + K) % K);
        lf_field_info info;
        memset(&info, 0, sizeof info);
        info.size = sizeof info;
        lf_field_get_info(self->field, &info);
        const uint64_t floats = 3u * (uint64_t)info.grid.dims[0] * (uint64_t)info.grid.dims[1] * (uint64_t)info.grid.dims[2];
        lf_result r = LF_OK;
        if (!self->player) r = lf_player_create(self->field, &self->player);
        if (r == LF_OK && floats * 4u > (uint64_t)INT32_MAX) r = LF_ERROR_BUFFER_TOO_SMALL;
        if (r == LF_OK) {
            api->godot_pool_byte_array_resize(&out, (godot_int)(floats * 4u));
            godot_pool_byte_array_write_access* w = api->godot_pool_byte_array_write(&out);
            r = lf_player_decode_frame(self->player, frame, (float*)api->godot_pool_byte_array_write_access_ptr(w), floats);
            api->godot_pool_byte_array_write_access_destroy(w);
        }
        if (r != LF_OK) {
            if (r == LF_ERROR_BUFFER_TOO_SMALL && floats * 4u > (uint64_t)INT32_MAX)
                set_error(self, "LoopField.decode_frame: the frame is larger than a PoolByteArray holds");
            else
                set_lf_error(self, "decode_frame");
            api->godot_pool_byte_array_resize(&out, 0);
        }
    }
    godot_variant v;
    api->godot_variant_new_pool_byte_array(&v, &out);
    api->godot_pool_byte_array_destroy(&out);
    return v;
}

/* ---- registration ---- */

void GDN_EXPORT godot_gdnative_init(godot_gdnative_init_options* options) {
    api = options->api_struct;
    for (unsigned i = 0; i < api->num_extensions; ++i)
        if (api->extensions[i]->type == GDNATIVE_EXT_NATIVESCRIPT)
            nativescript = (const godot_gdnative_ext_nativescript_api_struct*)api->extensions[i];
}

void GDN_EXPORT godot_gdnative_terminate(godot_gdnative_terminate_options* options) {
    (void)options;
    api = NULL;
    nativescript = NULL;
}

void GDN_EXPORT godot_nativescript_init(void* handle) {
    godot_instance_create_func c = {NULL, NULL, NULL};
    c.create_func = &create;
    godot_instance_destroy_func d = {NULL, NULL, NULL};
    d.destroy_func = &destroy;
    nativescript->godot_nativescript_register_class(handle, "LoopField", "Reference", c, d);
    struct {
        const char* name;
        godot_variant (*method)(godot_object*, void*, void*, int, godot_variant**);
    } methods[] = {{"open", &m_open},
                   {"get_error", &m_get_error},
                   {"sample", &m_sample},
                   {"sample_seconds", &m_sample_seconds},
                   {"sample_batch", &m_sample_batch},
                   {"sample_batch_seconds", &m_sample_batch_seconds},
                   {"frame_count", &m_frame_count},
                   {"fps", &m_fps},
                   {"bounds", &m_bounds},
                   {"info", &m_info},
                   {"decode_frame", &m_decode_frame}};
    const godot_method_attributes attributes = {GODOT_METHOD_RPC_MODE_DISABLED};
    for (size_t i = 0; i < sizeof methods / sizeof methods[0]; ++i) {
        godot_instance_method m = {NULL, NULL, NULL};
        m.method = methods[i].method;
        nativescript->godot_nativescript_register_method(handle, "LoopField", methods[i].name, attributes, m);
    }
}
