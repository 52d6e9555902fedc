/* test_catalog.c — the machine list and the one set of override rules
 * (server/model/catalog.h). Expectations are the rules as catalog.h states
 * them and the parameter values written here, read back from the params
 * struct the machine itself fills. */
#include <stdlib.h>
#include <string.h>

#include "catalog.h"
#include "forwarder/forwarder.h"
#include "fs_test.h"
#include "shovel/shovel.h"

static void test_machine_list(void **st)
{
    (void)st;
    assert_ptr_equal(fs_catalog_find("forwarder"), &fs_forwarder_model);
    assert_ptr_equal(fs_catalog_find("shovel"), &fs_shovel_model);
    assert_null(fs_catalog_find("excavator"));
    assert_null(fs_catalog_find(NULL));
    assert_true(fs_catalog_count() >= 2);
    for (unsigned i = 0; i < fs_catalog_count(); i++)
        assert_ptr_equal(fs_catalog_find(fs_catalog_at(i)->name), fs_catalog_at(i));
    assert_null(fs_catalog_at(fs_catalog_count()));
    assert_non_null(strstr(fs_catalog_names(), "forwarder"));
    assert_non_null(strstr(fs_catalog_names(), "shovel"));
}

/* A second descriptor may not take a built-in machine's name. */
static void test_add_refuses_a_taken_name(void **st)
{
    (void)st;
    fs_model impostor = fs_forwarder_model;
    assert_int_equal(fs_catalog_add(&impostor), -1);
    assert_int_equal(fs_catalog_add(&fs_forwarder_model), 0); /* same one: no-op */
    assert_ptr_equal(fs_catalog_find("forwarder"), &fs_forwarder_model);
}

static fs_fw_params *fw_params(const char *json, char *err, size_t errlen)
{
    return fs_catalog_params_text(&fs_forwarder_model, json, err, errlen);
}

/* Numbers, arrays, enumerations and booleans each reach the machine's
 * params as written. */
static void test_each_value_kind_applies(void **st)
{
    (void)st;
    char err[256] = "";
    fs_fw_params *p = fw_params("{\"tree_mass\": 500, \"qd\": [0.1, -0.2, 0.3], "
                                "\"control\": \"joystick\", \"check_valves\": false, "
                                "\"variant\": \"3dof\"}",
                                err, sizeof err);
    if (!p)
        fail_msg("rejected: %s", err);
    assert_close_abs(p->tree_mass, 500.0, 0);
    assert_close_abs(p->qd[0], 0.1, 0);
    assert_close_abs(p->qd[1], -0.2, 0);
    assert_close_abs(p->qd[2], 0.3, 0);
    assert_int_equal(p->control, FS_FW_CTRL_JOYSTICK);
    assert_int_equal(p->check_valves, 0);
    assert_int_equal(p->n_arm, 3); /* finalized: derived from the variant */
    free(p);

    p = fw_params("{\"check_valves\": true}", err, sizeof err);
    assert_non_null(p);
    assert_int_equal(p->check_valves, 1);
    free(p);

    /* No overrides: the machine's own defaults, finalized. */
    fs_fw_params d;
    fs_fw_params_default(&d);
    p = fw_params("", err, sizeof err);
    assert_non_null(p);
    assert_close_abs(p->tree_mass, d.tree_mass, 0);
    free(p);
}

/* Every refusal names the key (or element) at fault. */
static void test_refusals_name_the_key(void **st)
{
    (void)st;
    static const struct {
        const char *json, *named;
    } bad[] = {
        {"{\"no_such_parameter\": 1}", "no_such_parameter"},
        {"{\"tree_mass\": 1e400}", "overrides"}, /* does not even parse as a finite number */
        {"{\"tree_mass\": null}", "tree_mass"},
        {"{\"tree_mass\": {\"kg\": 5}}", "tree_mass"},
        {"{\"qd\": [0.1, \"x\", 0.3]}", "qd[1]"},
        {"{\"qd\": [0.1, [0.2], 0.3]}", "qd[1]"},
        {"{\"qd\": [0.1, 0.2, 0.3, 0.4]}", "qd[3]"}, /* past the end */
        {"{\"control\": \"telepathy\"}", "control"},
        {"{\"tree_mass\": -1}", "tree_mass"}, /* out of range */
        {"{\"tree_mass\": 1, \"tree_mass\": 2}", "tree_mass"},
        {"[1, 2]", "object"},
        {"{not json", "overrides"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        char err[256] = "";
        fs_fw_params *p = fw_params(bad[i].json, err, sizeof err);
        if (p)
            fail_msg("accepted %s", bad[i].json);
        if (!strstr(err, bad[i].named))
            fail_msg("%s -> \"%s\" does not name \"%s\"", bad[i].json, err, bad[i].named);
    }
}

/* The rules on a json_t built in C, where jansson cannot make a non-finite
 * number but a program may hand over any type. */
static void test_apply_on_json_values(void **st)
{
    (void)st;
    fs_shovel_params p;
    fs_shovel_model.params_default(&p);
    char err[256] = "";
    json_t *o = json_pack("{s:b}", "no_such_parameter", 1);
    assert_int_equal(fs_catalog_apply(fs_shovel_model.params_set, &p, o, err, sizeof err), -1);
    assert_non_null(strstr(err, "no_such_parameter"));
    json_decref(o);
    assert_int_equal(fs_catalog_apply(fs_shovel_model.params_set, &p, NULL, err, sizeof err), 0);
    o = json_array();
    assert_int_equal(fs_catalog_apply(fs_shovel_model.params_set, &p, o, err, sizeof err), -1);
    json_decref(o);
}

/* A remote instance's starting command comes from its own overrides: a
 * tree_mass override is in it. */
static void test_start_command_carries_overrides(void **st)
{
    (void)st;
    fs_fw_command c;
    char err[256] = "";
    assert_int_equal(
        fs_catalog_start_command(&fs_forwarder_model, "{\"tree_mass\": 750}", &c, err, sizeof err),
        0);
    assert_close_abs(c.tree_mass, 750.0, 0);
    assert_int_equal(c.reset, 0);
    assert_int_equal(fs_catalog_start_command(&fs_forwarder_model, "{\"tree_mass\": \"heavy\"}", &c,
                                              err, sizeof err),
                     -1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_machine_list),
        cmocka_unit_test(test_add_refuses_a_taken_name),
        cmocka_unit_test(test_each_value_kind_applies),
        cmocka_unit_test(test_refusals_name_the_key),
        cmocka_unit_test(test_apply_on_json_values),
        cmocka_unit_test(test_start_command_carries_overrides),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
