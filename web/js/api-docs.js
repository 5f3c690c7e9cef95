// The API's documentation page (/api/docs): Swagger UI, served from npm like the site's other
// libraries, started from this file because the Content-Security-Policy runs no inline script.
// swagger-ui-bundle.js, a classic deferred script, has run before this module (document order).
const root = document.getElementById("swagger-ui");

window.SwaggerUIBundle({
  url: root.dataset.openapiUrl,
  domNode: root,
  layout: "BaseLayout",
  presets: [window.SwaggerUIBundle.presets.apis],
  deepLinking: true,
});
