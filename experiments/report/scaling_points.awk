# Scaling summary -> the plots' point files (see data.sh); out = the folder.
# A box method's series is the cost model's K (boxes 0, files without a
# suffix, as direct's) or a fixed K (boxes 7: files kind7-...).
# The bars: the reported interval (95% for a repeat run's median, from the
# round spread pooled over the sizes), else the interquartile range, else the median itself
function lo() { return has("apply_lo_s") && v("apply_lo_s") != "" ? v("apply_lo_s") : v("apply_q1_s") != "" ? v("apply_q1_s") : v("apply_median_s") }
function hi() { return has("apply_hi_s") && v("apply_hi_s") != "" ? v("apply_hi_s") : v("apply_q3_s") != "" ? v("apply_q3_s") : v("apply_median_s") }
{
  s = v("scene"); m = v("method"); n = v("n")
  suffix = (v("boxes") == "" || v("boxes") == "0") ? "" : v("boxes")
  if (v("status") == "extrapolated") {
    print n, v("apply_median_s"), lo(), hi() > (out "/extrap" suffix "-" s "-" m ".dat")
    next
  }
  if (!ok()) next
  q1 = lo(); q3 = hi()
  print n, v("apply_median_s"), v("setup_s"), q1, q3, (v("k") != "" ? v("k") : "NaN") > (out "/time" suffix "-" s "-" m ".dat")
  # Log axes: an error of exactly zero is no point
  f = v("error_reference") == "sampled-apply" ? "errs" : "err"
  mx = v("max_abs") + 0 > 0 ? v("max_abs") : "NaN"
  mn = v("mean_abs") + 0 > 0 ? v("mean_abs") : "NaN"
  print n, mx, mn > (out "/" f suffix "-" s "-" m ".dat")
  # Both solved to the tolerance (up to converged_max_n)
  if (v("conv_max_abs") != "") {
    cx = v("conv_max_abs") + 0 > 0 ? v("conv_max_abs") : "NaN"
    cn = v("conv_mean_abs") + 0 > 0 ? v("conv_mean_abs") : "NaN"
    print n, cx, cn > (out "/conv" suffix "-" s "-" m ".dat")
  }
}
