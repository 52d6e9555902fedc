/* test_config_rtf.c — the configuration spells the real-time factor "rtf",
 * like the WebSocket protocol; "rate" (its old spelling) still means the
 * same, and giving both is refused with the key named. */
#include <string.h>

#include "config.h"
#include "fs_test.h"

static void test_rtf_and_its_old_spelling(void **st)
{
    (void)st;
    fs_config c;
    char err[256] = "";
    assert_int_equal(fs_config_parse(&c,
                                     "{\"defaults\": {\"rtf\": 2.5}, \"instances\": [{\"machine\":"
                                     " \"forwarder\", \"rtf\": 0.5}, {\"machine\": \"shovel\","
                                     " \"rate\": 4}]}",
                                     "test", err, sizeof err),
                     0);
    assert_close_abs(c.rate, 2.5, 0);
    assert_int_equal(c.n_boot, 2);
    assert_close_abs(c.boot[0].rate, 0.5, 0);
    assert_close_abs(c.boot[1].rate, 4.0, 0);
    fs_config_free(&c);

    assert_int_equal(fs_config_parse(&c, "{\"defaults\": {\"rate\": 3}}", "test", err, sizeof err),
                     0);
    assert_close_abs(c.rate, 3.0, 0);
    fs_config_free(&c);

    err[0] = 0;
    assert_int_equal(
        fs_config_parse(&c, "{\"defaults\": {\"rtf\": 1, \"rate\": 1}}", "test", err, sizeof err),
        -1);
    assert_non_null(strstr(err, "rtf"));
    /* The rule every create path shares still applies under the new name. */
    assert_int_equal(
        fs_config_parse(&c, "{\"defaults\": {\"rtf\": 1e-9}}", "test", err, sizeof err), -1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_rtf_and_its_old_spelling),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
