// Chart.js configurations of the dashboard's plots (Chart.js 3.9, the
// global `Chart` of chart.min.js). No animation: a live page redraws often.
const COLOURS = ['#1f6feb', '#d4a017', '#1a7f37', '#cf222e', '#8250df', '#bf3989', '#0a7ea4', '#6e7781'];

function base(extra = {}) {
  return {responsive: true, maintainAspectRatio: false, animation: false,
          plugins: {legend: {position: 'bottom'}}, ...extra};
}

export function barChart(labels, series, yTitle) {
  return {type: 'bar',
          data: {labels, datasets: series.map((s, i) => ({label: s.label, data: s.data,
                                                           backgroundColor: COLOURS[i % COLOURS.length]}))},
          options: base({scales: {y: {beginAtZero: true, title: {display: true, text: yTitle}, ticks: {precision: 0}}}})};
}

// A floating bar per label (its interval) with a point at the estimate.
export function rangeChart(labels, intervals, estimates) {
  return {type: 'bar',
          data: {labels, datasets: [
            {type: 'scatter', label: 'win rate', data: estimates.map((y, i) => ({x: labels[i], y})),
             backgroundColor: '#1d232a', pointRadius: 5},
            {label: '95% interval', data: intervals, backgroundColor: 'rgba(31,111,235,.35)', barPercentage: 0.4}]},
          options: base({indexAxis: 'x', scales: {x: {type: 'category'}, y: {min: 0, max: 1, title: {display: true, text: 'win rate'}}}})};
}

export function lineChart(xs, series, xTitle, twoAxes = false) {
  const scales = {x: {title: {display: true, text: xTitle}}};
  if (twoAxes) {
    scales.y = {position: 'left', title: {display: true, text: 'loss'}};
    scales.y1 = {position: 'right', min: 0, max: 1, grid: {drawOnChartArea: false}, title: {display: true, text: 'accuracy'}};
  }
  return {type: 'line',
          data: {labels: xs, datasets: series.map((s, i) => ({
            label: s.label, data: s.data, borderColor: COLOURS[i % COLOURS.length],
            backgroundColor: COLOURS[i % COLOURS.length], borderDash: s.dashed ? [6, 4] : undefined,
            pointRadius: xs.length > 60 ? 0 : 2, yAxisID: twoAxes ? (s.right ? 'y1' : 'y') : 'y'}))},
          options: base({scales})};
}
