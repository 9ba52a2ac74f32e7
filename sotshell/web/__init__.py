"""The browser view (`sotshell --web`): MuJoCo's web viewer on the robot, the SoT's markers, live plots.

`service.WebService` runs it (the viewer from `studio`, the page's port from `front`, the markers from
`scene`, the plot panel `panel.js` fed by the `WebPlot` entities); `chromium` drives a headless browser
for the tests and the README's picture.
"""
