// Requests to the authoring tool's server (src/server/authoring_api.cc; docs/authoring_tool.md).
// Every failure becomes an ApiError whose message is the server's {"error": ...} text, or says that
// the server did not answer, so the page can show it as it is.

export class ApiError extends Error {
  constructor(message, status) {
    super(message);
    this.status = status;
  }
}

async function send(url, options) {
  let response;
  try {
    response = await fetch(url, options);
  } catch (error) {
    if (error.name === 'AbortError') throw error;
    throw new ApiError('the server is not answering (is mib serve still running?)', 0);
  }
  if (!response.ok) {
    let message = `${response.status} ${response.statusText}`;
    try {
      const body = await response.json();
      if (body && typeof body.error === 'string') message = body.error;
    } catch (ignored) {
      // Not JSON: keep the status line.
    }
    throw new ApiError(message, response.status);
  }
  return response;
}

export async function getJson(url, signal) {
  return (await send(url, { signal })).json();
}

// POSTs `body` (a string: keys.json text) and returns the parsed JSON answer.
export async function postJson(url, body, signal) {
  const headers = { 'Content-Type': 'application/json' };
  return (await send(url, { method: 'POST', headers, body, signal })).json();
}

// POSTs `body` and returns the answer as a Blob (a file to download).
export async function postForBlob(url, body) {
  const headers = { 'Content-Type': 'application/json' };
  return (await send(url, { method: 'POST', headers, body })).blob();
}

// Offers `blob` as a download named `name`.
export function download(blob, name) {
  const url = URL.createObjectURL(blob);
  const link = document.createElement('a');
  link.href = url;
  link.download = name;
  document.body.appendChild(link);
  link.click();
  link.remove();
  setTimeout(() => URL.revokeObjectURL(url), 10000);
}
