/* report.c — HTML and JSON reports of exercise runs (report.h). The plots
 * are hand-written SVG polylines: a few lines of text per metric, where a
 * plotting library would add a dependency and a script to every report. */
#include "report.h"

#include <math.h>
#include <string.h>

static void esc(FILE *f, const char *s)
{
    for (; s && *s; s++) {
        switch (*s) {
        case '<':
            fputs("&lt;", f);
            break;
        case '>':
            fputs("&gt;", f);
            break;
        case '&':
            fputs("&amp;", f);
            break;
        case '"':
            fputs("&quot;", f);
            break;
        default:
            fputc(*s, f);
        }
    }
}

#define PW  640.0 /* plot width and height [px] */
#define PH  120.0
#define PAD 4.0

static void plot(FILE *f, const fs_scorer *s, const fs_score_log *log, const fs_score_series *se,
                 unsigned i)
{
    if (!se || se->n == 0) {
        fputs("<p>(no samples)</p>\n", f);
        return;
    }
    double lo = INFINITY, hi = -INFINITY, t1 = se->t[se->n - 1];
    for (size_t k = 0; k < se->n; k++) {
        double v = se->v[k * se->n_metrics + i];
        if (isfinite(v)) {
            lo = fmin(lo, v);
            hi = fmax(hi, v);
        }
    }
    if (!isfinite(lo))
        lo = hi = 0;
    if (hi - lo < 1e-12)
        hi = lo + 1, lo -= 0; /* a constant: a flat line at the bottom */
    if (t1 <= 0)
        t1 = 1;
    fprintf(f,
            "<svg width=\"%.0f\" height=\"%.0f\" viewBox=\"0 0 %.0f %.0f\" "
            "xmlns=\"http://www.w3.org/2000/svg\" role=\"img\">\n"
            "<rect x=\"0\" y=\"0\" width=\"%.0f\" height=\"%.0f\" fill=\"#fafafa\" "
            "stroke=\"#ccc\"/>\n",
            PW, PH + 16, PW, PH + 16, PW, PH);
    /* rule firings on this metric: red ticks at their time */
    for (unsigned k = 0; k < log->n; k++) {
        if ((unsigned)s->ex->rules[log->ev[k].rule].metric != i)
            continue;
        double x = PAD + (PW - 2 * PAD) * log->ev[k].t / t1;
        fprintf(f,
                "<line x1=\"%.1f\" y1=\"0\" x2=\"%.1f\" y2=\"%.0f\" stroke=\"%s\" "
                "stroke-dasharray=\"3,2\"/>\n",
                x, x, PH, log->ev[k].points < 0 ? "#c00" : "#080");
    }
    fputs("<polyline fill=\"none\" stroke=\"#036\" stroke-width=\"1.5\" points=\"", f);
    for (size_t k = 0; k < se->n; k++) {
        double v = se->v[k * se->n_metrics + i];
        if (!isfinite(v))
            continue;
        double x = PAD + (PW - 2 * PAD) * se->t[k] / t1;
        double y = PH - PAD - (PH - 2 * PAD) * (v - lo) / (hi - lo);
        fprintf(f, "%.1f,%.1f ", x, y);
    }
    fprintf(f,
            "\"/>\n<text x=\"2\" y=\"%.0f\" font-size=\"11\">0 s</text>"
            "<text x=\"%.0f\" y=\"%.0f\" font-size=\"11\" text-anchor=\"end\">%.1f s</text>"
            "<text x=\"%.0f\" y=\"12\" font-size=\"11\" text-anchor=\"end\">max %.4g</text>"
            "<text x=\"%.0f\" y=\"%.0f\" font-size=\"11\" text-anchor=\"end\">min %.4g</text>\n"
            "</svg>\n",
            PH + 14, PW - 2, PH + 14, t1, PW - 6, hi, PW - 6, PH - 6, lo);
}

int fs_report_html(FILE *f, const fs_scorer *s, const fs_score_log *log,
                   const fs_score_series *series, const char *trainee, const char *recording)
{
    const fs_exercise *ex = s->ex;
    fputs("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>", f);
    esc(f, ex->title);
    fputs("</title>\n<style>body{font-family:sans-serif;max-width:720px;margin:1em auto}"
          "table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:2px 6px;"
          "text-align:left}.neg{color:#c00}.pos{color:#080}</style></head><body>\n<h1>",
          f);
    esc(f, ex->title);
    fputs("</h1>\n<table class=\"summary\">\n<tr><th>trainee</th><td id=\"trainee\">", f);
    esc(f, trainee ? trainee : "—");
    fputs("</td></tr>\n<tr><th>exercise</th><td>", f);
    esc(f, ex->name);
    fputs("</td></tr>\n<tr><th>machine</th><td>", f);
    esc(f, ex->machine);
    fprintf(f, "</td></tr>\n<tr><th>score</th><td id=\"score\">%.6g</td></tr>\n", s->score);
    fprintf(f, "<tr><th>goal</th><td>%s</td></tr>\n", s->goal ? "reached" : "not reached");
    if (s->goal)
        fprintf(f, "<tr><th>goal at</th><td>%.2f s</td></tr>\n", s->goal_t - s->t0);
    fprintf(f, "<tr><th>duration</th><td>%.2f s (limit %.0f s)</td></tr>\n",
            s->started ? s->t - s->t0 : 0.0, ex->time_limit_s);
    if (recording) {
        fputs("<tr><th>recording</th><td><a href=\"", f);
        esc(f, recording);
        fputs("\">", f);
        esc(f, recording);
        fputs("</a></td></tr>\n", f);
    }
    fputs("</table>\n<h2>Breakdown</h2>\n<table class=\"breakdown\"><tr><th>rule</th>"
          "<th>points</th><th>fired</th><th>total</th></tr>\n",
          f);
    fprintf(f, "<tr><td>base</td><td></td><td></td><td>%.6g</td></tr>\n", ex->base_score);
    for (unsigned i = 0; i < ex->n_rules; i++) {
        const fs_ex_rule *r = &ex->rules[i];
        fputs("<tr><td>", f);
        esc(f, r->message);
        if (s->r[i].fired)
            fprintf(f, "</td><td>%+.6g</td><td>%u</td><td class=\"%s\">%+.6g</td></tr>\n",
                    r->points, s->r[i].fired, r->points < 0 ? "neg" : "pos",
                    r->points * s->r[i].fired);
        else
            fprintf(f, "</td><td>%+.6g</td><td>0</td><td>0</td></tr>\n", r->points);
    }
    fputs("</table>\n<h2>Rules that fired</h2>\n<table class=\"events\"><tr><th>time</th>"
          "<th>rule</th><th>metric value</th><th>points</th><th>score</th></tr>\n",
          f);
    for (unsigned k = 0; k < log->n; k++) {
        const fs_score_event *ev = &log->ev[k];
        fprintf(f, "<tr><td>%.2f s</td><td>", ev->t);
        esc(f, ex->rules[ev->rule].message);
        fprintf(f, "</td><td>%.4g</td><td>%+.6g</td><td>%.6g</td></tr>\n", ev->value, ev->points,
                ev->score);
    }
    if (log->lost)
        fprintf(f, "<tr><td colspan=\"5\">… and %u more</td></tr>\n", log->lost);
    fputs("</table>\n<h2>Faults</h2>\n<table class=\"faults\"><tr><th>time</th>"
          "<th>fault</th><th>target</th><th>action</th><th>value</th></tr>\n",
          f);
    for (unsigned k = 0; k < log->n_faults; k++) {
        const fs_fault_note *n = &log->faults[k];
        fprintf(f, "<tr><td>%.2f s</td><td>", n->t);
        esc(f, n->fault);
        fputs("</td><td>", f);
        esc(f, n->target);
        fprintf(f, "</td><td>%s</td><td>%.4g</td></tr>\n", n->clear ? "clear" : "inject", n->value);
    }
    if (!log->n_faults)
        fputs("<tr><td colspan=\"5\">none</td></tr>\n", f);
    fputs("</table>\n<h2>Metrics</h2>\n", f);
    for (unsigned i = 0; i < ex->n_metrics; i++) {
        const fs_ex_metric *m = &ex->metrics[i];
        fputs("<h3>", f);
        esc(f, m->name);
        fprintf(f, " (%s", fs_metric_kind_name(m->kind));
        if (m->has_field) {
            fputs(" of ", f);
            esc(f, m->field.field->name);
        }
        fprintf(f, "): %.6g ", s->m[i].value);
        if (strcmp(m->unit, "1")) /* a count or ratio needs no unit */
            esc(f, m->unit);
        fputs("</h3>\n", f);
        plot(f, s, log, series, i);
    }
    fputs("</body></html>\n", f);
    return ferror(f) ? -1 : 0;
}

json_t *fs_report_json(const fs_scorer *s, const fs_score_log *log, const fs_score_series *series,
                       const char *trainee, const char *recording)
{
    json_t *o = fs_score_result_json(s, log, trainee, recording);
    if (!series)
        return o;
    json_t *se = json_object(), *t = json_array();
    for (size_t k = 0; k < series->n; k++)
        json_array_append_new(t, json_real(series->t[k]));
    json_object_set_new(se, "t", t);
    for (unsigned i = 0; i < series->n_metrics; i++) {
        json_t *v = json_array();
        for (size_t k = 0; k < series->n; k++)
            json_array_append_new(v, json_real(series->v[k * series->n_metrics + i]));
        json_object_set_new(se, s->ex->metrics[i].name, v);
    }
    json_object_set_new(o, "series", se);
    return o;
}
