# Everything of one ramone-tune deployment lives in this namespace.
apiVersion: v1
kind: Namespace
metadata:
  name: ramone-tune
  labels:
    app.kubernetes.io/name: ramone-tune
